# The default suite's turn to starboard (configs/benchmarks/default.yaml): 900 m north, 60 deg to starboard, 700 m.
name: turn_starboard
description: "900 m, a 60 deg turn to starboard, 700 m; BF 7 and 9, weather on the port beam"
env: trackkeeping_dogleg_starboard
scenarios: [bf7, bf9]
directions:
  port_beam: {wind_deg: 270, waves_deg: 300, current_deg: 270}
seeds: [700000]   # held out: never a training (seed 0, ships 0..n_envs-1) or validation (900000+) seed
duration_s: null
settle_s: 60
steady_s: 300
max_batch: 64
