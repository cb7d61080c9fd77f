# The autopilot a trawler has today (agents/autopilot.py): integral LOS guidance, rudder PID, rpm PI for the
# speed through the water with a torque guard, and the bow azimuth thruster on the lateral demand the rudder
# can't meet. Gains hand-tuned in closed loop on BF 0-9 from several directions; every key is explained
# in agents/autopilot.py and agents/guidance.py.
controller: autopilot
description: LOS autopilot (integral LOS + crab feed-forward), rudder PID, rpm PI with torque guard, thruster on the lateral demand
params:
  guidance:
    lookahead_lpp: 2.0        # Delta = 2 L = 157 m (control.md: 1.5-3 L for a slow ship)
    integral_gain: 0.25       # integral LOS sigma: the residual drift (overdamped with Delta = 2 L at 3 kn)
    crab: {enabled: true, time_constant_s: 150, max_deg: 80, min_speed_m_s: 0.5}  # measured drift feed-forward
    turn_advance_m: 100.0
    max_offset_deg: 80.0      # desired heading at most 80 deg off the track: the settled balance in BF 9 on the beam
                              # heads 70 deg off it (ship.trim; 55 deg, the old bound, set the ship 100 m off there)
  heading: {kp: 2.0, ki: 0.15, kd: 20.0, rudder_limit_deg: 35.0, integral_limit_deg: 20.0}
  speed: {enabled: true, kp_rpm_per_m_s: 10.0, ki_rpm_per_m: 0.2, torque_limit: 0.95, integral_limit_rpm: 12.0}
  thruster: {enabled: true, lateral_gain_per_m: 0.02, rate_gain_per_m_s: 0.5, deadband_m: 1.0, ramp_m: 5.0,
             yaw_gain: 1.0, ahead_gain_per_m_s: 1.0, max_fraction: 1.0}
