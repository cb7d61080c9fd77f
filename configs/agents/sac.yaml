# A shipped learned policy (agents/sb3_policy.py): the model, its VecNormalize statistics, the training config,
# curves and the exact command are in the folder; evaluated deterministically. Not in evaluate.py's default list
# (a learned kind): name it, e.g. --controllers autopilot,sac
controller: sb3
description: SAC 128x128, unconstrained (policies/sac), retrained on the gear's task (best validation at 1.5 M steps of a 75-minute run)
params: {policy: policies/sac}
