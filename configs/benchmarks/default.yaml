# The default comparison (issue 10): the straight 800 m trawl line at 3 kn through the water with the 40 t
# trawl, in BF 6-9 (configs/scenarios/bf6..bf9: gusty NPD wind, waves, 0.75 m/s current), wind, waves and
# current combined from four sets of directions including the starboard beam, two seeds each (initial offset
# and heading, gusts): 32 episodes per controller, the same for every controller. Directions are where the
# weather comes FROM, degrees clockwise from north, the track running north (course 0).
name: default
description: Straight trawl line, BF 6-9, wind/waves/current from ahead, the beam, the quarter and crossed; 2 seeds
env: trackkeeping
scenarios: [bf6, bf7, bf8, bf9]
directions:
  head: {wind_deg: 0, waves_deg: 0, current_deg: 0}            # everything against the tow
  beam: {wind_deg: 90, waves_deg: 90, current_deg: 90}         # everything from the starboard beam (paper 004 Fig 17)
  quarter: {wind_deg: 135, waves_deg: 135, current_deg: 135}   # from the starboard quarter (the capability polar's hardest)
  crossed: {wind_deg: 270, waves_deg: 270, current_deg: 45}    # wind and waves from port, current from the starboard bow
seeds: [0, 1]
duration_s: null      # the environment's per-episode time limit (the track at 0.75 x 3 kn through the water)
settle_s: 60          # metrics after the first minute
steady_s: 300         # and the steady RMS cross-track after the start transient (agents/metrics.py)
max_batch: 64
