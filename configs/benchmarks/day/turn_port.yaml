# The default suite's turn to port (configs/benchmarks/default.yaml): 900 m north, 60 deg to port, 700 m.
name: turn_port
description: "900 m, a 60 deg turn to port, 700 m; BF 7 and 9, weather on the starboard bow"
env: trackkeeping_dogleg_port
scenarios: [bf7, bf9]
directions:
  starboard_bow: {wind_deg: 45, waves_deg: 15, current_deg: 45}
seeds: [700000]   # held out: never a training (seed 0, ships 0..n_envs-1) or validation (900000+) seed
duration_s: null
settle_s: 60
steady_s: 300
max_batch: 64
