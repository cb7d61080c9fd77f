# trawlgym/TrackKeeping-BF9-v0: the default task (trackkeeping.yaml) in Beaufort 9 only
# (configs/scenarios/bf9.yaml: gusty wind, waves, 0.75 m/s current), random directions each episode.
name: trackkeeping_bf9
description: Straight 1500 m trawl line (3 warp lengths), BF 9, random directions
weather: {scenarios: [bf9], random_directions: true}
track: {kind: straight, length_m: 1500, course_deg: 0}  # the default task's (trackkeeping.yaml)
