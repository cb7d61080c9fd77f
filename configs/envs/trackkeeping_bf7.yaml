# trawlgym/TrackKeeping-BF7-v0: the default task (trackkeeping.yaml) in Beaufort 7 only
# (configs/scenarios/bf7.yaml: gusty wind, waves, 0.75 m/s current), random directions each episode.
name: trackkeeping_bf7
description: Straight 1500 m trawl line (3 warp lengths), BF 7, random directions
weather: {scenarios: [bf7], random_directions: true}
track: {kind: straight, length_m: 1500, course_deg: 0}  # the default task's (trackkeeping.yaml)
