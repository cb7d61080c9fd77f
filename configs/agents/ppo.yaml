# A shipped learned policy (agents/sb3_policy.py): the model, its VecNormalize statistics, the training config,
# curves and the exact command are in the folder; evaluated deterministically. Not in evaluate.py's default list
# (a learned kind): name it, e.g. --controllers autopilot,ppo
controller: sb3
description: PPO 64x64, unconstrained (policies/ppo; configs/train/ppo.yaml), trained on the gear's task (issue 17)
params: {policy: policies/ppo}
