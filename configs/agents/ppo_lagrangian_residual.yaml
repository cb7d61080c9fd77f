# A shipped learned policy (agents/sb3_policy.py), residual on the autopilot (agents/residual.py): its action is
# the autopilot's plus 0.5 x the network's correction, the autopilot built here for the environment; trained on the
# haul mixture (configs/train/ppo_lagrangian_residual_fast.yaml: hauls, turns both ways, dog-legs, heavy gear, MMG
# rudder) with a multiplier per Beaufort number. policies/README.md has its training and seed spread.
controller: sb3
description: PPO-Lagrangian (a multiplier per BF), residual on the autopilot, haul mixture (policies/ppo_lagrangian_residual)
params: {policy: policies/ppo_lagrangian_residual}
