# Generalisation (issue 11 item 6): 800 m of warp instead of 500 m (configs/vessels/trawler_long_warp.yaml)
# Conditions outside the learned policies' training distribution (they trained on configs/envs/trackkeeping.yaml:
# the straight 800 m line, BF 6-9 with the Beaufort table's 0.75 m/s current, the trawler's default models and
# gear). The MPC predicts with the default trawler (its model is not told of the variant: a mismatch like the
# policies'). Directions as the default suite; seeds 500000-500001 (never a training or validation seed).
# One condition of configs/benchmarks/generalisation.yaml; run with the others (the table reads each controller's
# values here against the reference condition, generalisation/reference.yaml):
#   python evaluate.py --suite generalisation --out DIR
# or alone: python evaluate.py --suite generalisation/long_warp --out DIR
name: generalisation_long_warp
description: "800 m of warp instead of 500 m (configs/vessels/trawler_long_warp.yaml)"
env: trackkeeping
scenarios: [bf7_long_warp, bf9_long_warp]
directions:
  head: {wind_deg: 0, waves_deg: 0, current_deg: 0}
  beam: {wind_deg: 90, waves_deg: 90, current_deg: 90}
  quarter: {wind_deg: 135, waves_deg: 135, current_deg: 135}
  crossed: {wind_deg: 270, waves_deg: 270, current_deg: 45}
seeds: [500000, 500001]
duration_s: null
settle_s: 60
max_batch: 64
