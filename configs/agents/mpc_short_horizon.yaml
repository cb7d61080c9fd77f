# The ablation of the MPC's horizon (issue 18 item 2): the 60 s horizon of 12 x 5 s intervals the MPC had before,
# everything else as configs/agents/mpc.yaml. On a BF 8 haul with the weather on the starboard quarter (a 0.75 m/s
# beam current, validation seed 900001) it lets the gear drift out of the corridor: the plan turns the ship back to
# the course in its last 20 s and never does it (the turn moves on with the horizon), while the 300 s horizon sees
# the gear come back and holds it (docs/benchmark.md, "The MPC's horizon").
controller: mpc
description: NMPC with the 60 s horizon of 12 x 5 s intervals (ablation of the 300 s horizon)
params: {config: mpc, overrides: {horizon_s: 60.0, intervals: 12, first_interval_s: null}}
