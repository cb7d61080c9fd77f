# The ablation of the MPC's corridor round a corner (issue 18): the corridor bounds the gear against its present leg
# at every node of the plan (mpc/config.py GearSpec ``corridor_leg: present``), as before, instead of against the leg
# the env would give the gear at each node; everything else as configs/agents/mpc.yaml. Round a corner the plan pays
# the next leg's positions as corridor exits, holds the ship back from the turn and drags the gear across it
# (docs/benchmark.md, "The MPC round a corner").
controller: mpc
description: NMPC with the corridor against the gear's present leg at every node (ablation)
params: {config: mpc, overrides: {gear: {corridor_leg: present}}}
