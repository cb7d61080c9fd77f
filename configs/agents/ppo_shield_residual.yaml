# A shipped learned policy (agents/sb3_policy.py), residual on the autopilot (agents/residual.py) behind the rpm
# torque shield (margin 5 %, the nominal trawler's chart: agents/shield.py): its action is the autopilot's plus
# 0.5 x the network's correction, then shielded; trained on the haul mixture (configs/train/ppo_shield_residual.yaml).
controller: sb3
description: PPO behind the rpm shield, residual on the autopilot, haul mixture (policies/ppo_shield_residual)
params: {policy: policies/ppo_shield_residual}
