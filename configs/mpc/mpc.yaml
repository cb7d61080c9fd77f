# The torque-constrained NMPC track-keeper (mpc/; agents/mpc_controller.py, configs/agents/mpc.yaml).
# Keys: mpc/config.py (units in the names). Weights multiply squared, scaled residuals per second of horizon.
name: mpc
description: NMPC, 300 s horizon of 16 intervals from 5 s growing to 45 s, RTI with HPIPM, engine load (propeller + thruster PTO) <= 0.95 (soft, exact L1); the gear's track at the trawl speed
# The horizon sees the gear's answer (a warp length at the trawling speed, about 5 min): 16 intervals, the first 5 s,
# each 1.16 times the last (5.0, 5.8, ... 45.3 s). With 60 s (12 x 5 s) the plan deferred the turn back to the course
# to its last intervals and never made it, and the gear drifted out of the corridor in BF 8-9 from the starboard
# quarter (configs/agents/mpc_short_horizon.yaml, docs/benchmark.md "The MPC's horizon").
horizon_s: 300.0
intervals: 16
first_interval_s: 5.0
prediction:
  sharpness: 1.0e-3      # abs/fmin/fmax rounded over 1e-3 (units of the argument)
  blend: 1.0e-2          # where blended by a sigmoid over 1e-2
  rk4_step_s: 0.625      # 8 RK4 steps per 5 s interval (the shaft's -3.4 1/s pole needs h < 0.8 s)
  trawl_model: quasi_static_gear  # the towed gear without its inertia: the warp slackens as the plant's (ship/trawl.py)
  # The far horizon (intervals from 25 s on): the shaft at its set point and the pod's slew rounded over 5 s, in RK4
  # steps of 5 s (103 steps where 488 were needed; mpc/prediction.py interval_expression). The shaft's fast pole
  # (-3.3 1/s) is what held the step at 0.625 s; its slow pole (-0.15 1/s) has decayed to 2 % by 25 s. The next
  # fastest mode is the thrust's lag (-0.2 1/s: 5 s steps keep it within 2 %). 300 s from a BF 9 beam plan: the
  # ship 1.3 m and the gear 0.5 m from the full dynamics at 0.125 s steps (docs/benchmark.md).
  quasi_steady_from_s: 25.0
  far_rk4_step_s: 5.0
weights:
  # 5 per (10 m)^2 s: with 1.0 the torque-limited MPC, set 100-140 m off the line by BF 9 from the beam at the
  # start, kept its speed instead of coming back (success 0.75, 41.5 m RMS in BF 9); with 5.0 it comes back
  # (1.00, 23.6 m) at 0.02-0.13 m/s RMS speed error instead of 0.01-0.10 (README, "MPC weights").
  cross_track: 5.0       # per (10 m)^2 s, the ship's distance from its path (on the gear's task the path of agents/gear_path.py)
  speed: 1.0             # per (0.25 m/s)^2 s, the trawl speed (the gear through the water) against the trawling speed
  yaw_rate: 0.1          # per (0.5 deg/s)^2 s
  rudder: 0.05
  thrust: 0.05
  rpm: 0.02
  rudder_rate: 0.05
  rpm_rate: 0.05
  azimuth_rate: 0.05     # the pod's slew (the commanded force turns it)
  thrust_rate: 0.05      # the commanded force's size less the thrust (what the lag still has to follow)
  heading: 0.01          # towards the crab into the estimated cross current
  thruster_side: 0.01    # azimuth towards the weather side of the estimated steady lateral load
  terminal: 10.0         # s of the last node's state terms
gear:
  steering: line         # the ship keeps the gear's path (agents/gear_path.py; gains in configs/agents/mpc.yaml)
  heading_reference: trim  # the heading term on the gear's line pulls towards the settled tow's crab (ship.trim; mpc/config.py)
  heading_weight: 0.01
  crab_refresh_s: 30.0
  terminal_reference: trim  # the last node's rudder and rpm references are the settled tow's: the terminal residuals vanish on ship.trim's balance
  gain: 1.0              # steering: lead only (the ablation, mpc/shooting.py): k of e_g + tau / (1 + k) de_g/dt
scales: {cross_track_m: 10.0, speed_ms: 0.25, yaw_rate_deg_s: 0.5, heading_deg: 10.0}
constraints:
  torque: true
  torque_margin: 0.05    # L = (Q_prop + Q_PTO) / Q_rated <= 0.95 in the prediction (model error and gusts take the rest)
  thruster_power_kw: 1200.0
  corridor_fraction: 0.8
  heading_max_deg: 60.0
  heading_margin_deg: 15.0  # the bound is at least the present |heading| + 15 deg: never below the crab already held
  penalty: 1000.0        # L1 weight of the corridor, heading and power slacks (per unit, per node)
  torque_penalty: 1.0e+5 # L1 weight of the torque slack: above its multiplier even far off the line (exact)
  penalty_quadratic: 1.0e-3
solver:
  mode: rti
  cold_start: sqp        # 60 SQP iterations of the compiled problem, 2.5 s; IPOPT on this horizon's NLP in the CasADi VM took 109 s
  cold_start_iterations: 60
  qp_max_iter: 50
  ipopt_max_iter: 200
  time_budget_s: 5.0   # a counted safety net (mpc/config.py SolverSpec): never the normal path
  step_limits: {rpm: 3.0, rudder_rad: 0.15, thrust_kn: 60.0}  # thrust_kn: each component of the commanded force
