# trawlgym/TrackKeeping-BF6-v0: the default task (trackkeeping.yaml) in Beaufort 6 only
# (configs/scenarios/bf6.yaml: gusty wind, waves, 0.75 m/s current), random directions each episode.
name: trackkeeping_bf6
description: Straight 1500 m trawl line (3 warp lengths), BF 6, random directions
weather: {scenarios: [bf6], random_directions: true}
track: {kind: straight, length_m: 1500, course_deg: 0}  # the default task's (trackkeeping.yaml)
