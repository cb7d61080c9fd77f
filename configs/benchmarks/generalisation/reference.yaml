# Generalisation (issue 11 item 6): the reference condition: the training conditions themselves (the straight 800 m
# line, the default trawler and gear, BF 7 and 9 with the Beaufort table's 0.75 m/s current), on the same directions
# and held-out seeds as the other conditions, so each condition of configs/benchmarks/generalisation.yaml differs
# from it in one thing only and its degradation is read against it (same controller, BF, directions and seeds).
# Run with the other conditions (the table shows each controller's reference -> condition values):
#   python evaluate.py --suite generalisation --out DIR
# or alone: python evaluate.py --suite generalisation/reference --out DIR
name: generalisation_reference
description: "the training conditions (straight line, default trawler, BF 7 and 9) on the held-out seeds: the reference"
env: trackkeeping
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
