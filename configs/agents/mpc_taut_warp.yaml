# The ablation of the MPC's gear prediction (issue 18 item 4): the smooth taut-warp trawl the MPC predicted with
# before (ship/trawl.py 'taut': the gear always a warp length astern, pulling with the square of the towing point's
# speed along the warp), everything else as configs/agents/mpc.yaml. Where the ship swings back towards its gear in
# a turn the taut warp still pulls, and harder the faster the ship closes: the plan's rollouts left the finite
# numbers in 8 of 44 windows of the BF 7 turn (python -m agents.prediction_study --controller mpc), against none
# with the quasi-static gear; on this release's turns the same track, 556 failed QPs against 146 (docs/benchmark.md,
# "The MPC round a corner").
controller: mpc
description: NMPC predicting the trawl with a taut warp (ablation of the quasi-static gear)
params: {config: mpc, overrides: {prediction: {trawl_model: taut}}}
