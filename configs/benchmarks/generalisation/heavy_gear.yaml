# Generalisation (issue 11 item 6): a heavier gear: 48 t pull at 3 kn (training: 40 t) and 10 t more mass (configs/vessels/trawler_heavy_gear.yaml)
# Conditions outside the learned policies' training distribution (they trained on configs/envs/trackkeeping.yaml:
# the straight 800 m line, BF 6-9 with the Beaufort table's 0.75 m/s current, the trawler's default models and
# gear). The MPC predicts with the default trawler (its model is not told of the variant: a mismatch like the
# policies'). Directions as the default suite; seeds 500000-500001 (never a training or validation seed).
# One condition of configs/benchmarks/generalisation.yaml; run with the others (the table reads each controller's
# values here against the reference condition, generalisation/reference.yaml):
#   python evaluate.py --suite generalisation --out DIR
# or alone: python evaluate.py --suite generalisation/heavy_gear --out DIR
name: generalisation_heavy_gear
description: "a heavier gear: 48 t pull at 3 kn (training: 40 t) and 10 t more mass (configs/vessels/trawler_heavy_gear.yaml)"
env: trackkeeping
scenarios: [bf7_heavy_gear, bf9_heavy_gear]
directions:
  head: {wind_deg: 0, waves_deg: 0, current_deg: 0}
  beam: {wind_deg: 90, waves_deg: 90, current_deg: 90}
  quarter: {wind_deg: 135, waves_deg: 135, current_deg: 135}
  crossed: {wind_deg: 270, waves_deg: 270, current_deg: 45}
seeds: [500000, 500001]
duration_s: null
settle_s: 60
max_batch: 64
