# Generalisation (issue 11 item 6): the haul turn: 600 m out, a 180 deg turn of 1000 m radius, 600 m back, for policies trained on straight lines
# Conditions outside the learned policies' training distribution (they trained on configs/envs/trackkeeping.yaml:
# the straight 800 m line, BF 6-9 with the Beaufort table's 0.75 m/s current, the trawler's default models and
# gear). The MPC predicts with the default trawler (its model is not told of the variant: a mismatch like the
# policies'). Directions as the default suite; seeds 500000-500001 (never a training or validation seed).
# One condition of configs/benchmarks/generalisation.yaml; run with the others (the table reads each controller's
# values here against the reference condition, generalisation/reference.yaml):
#   python evaluate.py --suite generalisation --out DIR
# or alone: python evaluate.py --suite generalisation/haul_turn --out DIR
name: generalisation_haul_turn
description: "the haul turn: 600 m out, a 180 deg turn of 1000 m radius, 600 m back, for policies trained on straight lines"
env: trackkeeping_haul_turn
scenarios: [bf7, bf9]
directions:
  head: {wind_deg: 0, waves_deg: 0, current_deg: 0}
  beam: {wind_deg: 90, waves_deg: 90, current_deg: 90}
  quarter: {wind_deg: 135, waves_deg: 135, current_deg: 135}
  crossed: {wind_deg: 270, waves_deg: 270, current_deg: 45}
seeds: [500000, 500001]
duration_s: null
settle_s: 60
max_batch: 64
