# The same NMPC without the shaft-torque constraint (the comparison that shows the constraint binds).
# Everything else as configs/mpc/mpc.yaml.
name: mpc_unconstrained
description: NMPC as mpc.yaml without the engine-load constraint
horizon_s: 300.0
intervals: 16
first_interval_s: 5.0
prediction: {sharpness: 1.0e-3, blend: 1.0e-2, rk4_step_s: 0.625, trawl_model: quasi_static_gear,
             quasi_steady_from_s: 25.0, far_rk4_step_s: 5.0}
weights: {cross_track: 5.0, speed: 1.0, yaw_rate: 0.1, rudder: 0.05, thrust: 0.05, rpm: 0.02, rudder_rate: 0.05,
          rpm_rate: 0.05, azimuth_rate: 0.05, thrust_rate: 0.05, heading: 0.01, thruster_side: 0.01, terminal: 10.0}
gear: {steering: line, heading_reference: trim, heading_weight: 0.01, crab_refresh_s: 30.0, terminal_reference: trim, gain: 1.0}
scales: {cross_track_m: 10.0, speed_ms: 0.25, yaw_rate_deg_s: 0.5, heading_deg: 10.0}
constraints: {torque: false, torque_margin: 0.05, thruster_power_kw: 1200.0, corridor_fraction: 0.8, heading_max_deg: 60.0, heading_margin_deg: 15.0,
              penalty: 1000.0, torque_penalty: 1.0e+5, penalty_quadratic: 1.0e-3}
solver: {mode: rti, cold_start: sqp, cold_start_iterations: 60, qp_max_iter: 50, ipopt_max_iter: 200, time_budget_s: 5.0,
         step_limits: {rpm: 3.0, rudder_rad: 0.15, thrust_kn: 60.0}}
