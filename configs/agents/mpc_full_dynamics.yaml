# The ablation of the MPC's far horizon (issue 18 items 2 and 5): every interval predicted with the full shaft,
# governor and pod dynamics in 0.625 s RK4 steps (488 steps over the 300 s horizon), as before this release, instead
# of the quasi-steady shaft and pod in 5 s steps from 25 s on (103 steps). Everything else as configs/agents/mpc.yaml.
controller: mpc
description: NMPC with the full dynamics over the whole horizon (ablation of the quasi-steady far horizon)
params: {config: mpc, overrides: {prediction: {quasi_steady_from_s: null}}}
