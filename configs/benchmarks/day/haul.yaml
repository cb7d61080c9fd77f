# The default suite's straight hauls (configs/benchmarks/default.yaml): 1,500 m north, BF 6-9, two weather sides.
name: haul
description: "the straight 1,500 m haul, BF 6-9, weather on the port bow and on the starboard quarter"
env: trackkeeping
scenarios: [bf6, bf7, bf8, bf9]
directions:
  port_bow: {wind_deg: 330, waves_deg: 0, current_deg: 0}                # against the tow, from the port bow
  starboard_quarter: {wind_deg: 135, waves_deg: 105, current_deg: 90}    # the capability polar's hardest quarter
seeds: [700000]   # held out: never a training (seed 0, ships 0..n_envs-1) or validation (900000+) seed
duration_s: null      # the environment's per-episode time limit (the track at 0.75 x 3 kn through the water)
settle_s: 60          # metrics after the first minute
steady_s: 300         # and the steady RMS cross-track after the gear's answer time (agents/metrics.py)
max_batch: 64
