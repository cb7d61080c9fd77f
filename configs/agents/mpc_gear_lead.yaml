# The ablation of the MPC's gear steering (mpc/shooting.py): the cost pays the predicted gear's lead
# e_g + tau / (1 + k) de_g/dt instead of keeping the ship on the gear's path (agents/gear_path.py), on the 60 s horizon it was measured
# with. Everything else as configs/agents/mpc.yaml. Not in the main comparison: it shows why the cascade is there.
controller: mpc
description: NMPC paying the predicted gear's lead on its 60 s horizon (ablation of the gear's line)
params: {config: mpc, overrides: {gear: {steering: lead}, horizon_s: 60.0, intervals: 12, first_interval_s: null}}
