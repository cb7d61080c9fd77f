# A haul with a 60 deg course change to port (issue 17: the haul turn both ways): 900 m north, then 700 m on
# 300 deg; otherwise configs/envs/trackkeeping.yaml. The gear, about 540 m astern of midships, cuts
# the corner unless the ship leads it round.
name: trackkeeping_dogleg_port
description: 900 m haul, 60 deg turn to port, 700 m haul; BF 6-9, random directions
track: {kind: waypoints, points_m: [[0, 0], [900, 0], [1250, -606.2]]}
weather:
  scenarios: [bf6, bf7, bf8, bf9]
  random_directions: true
  wave_spread_deg: 30        # waves from the wind direction +- 30 deg
  gust_components: 200       # harmonics per ship (ship.gusts default)
corridor_half_width_lpp: 2.0 # terminate beyond 2 L (157 m) off the track
speed_margin: 0.25
success_cross_track_m: 25
actions: {rpm_range: [76, 100], thruster: true, thruster_deadband: 0.02}
initial: {cross_track_m: 20, heading_deg: 10, settled: true}  # settled in the mean weather (ship.trim)
reward:                      # envs/rewards.py: a step on schedule on the line at 3 kn through the water pays 1
  weights: {progress: 1.0, cross_track: 0.5, heading: 0.0, speed: 0.5, rudder: 0.05, rpm: 0.05, thruster: 0.02, corridor_exit: 50.0}
  cross_track_scale_m: null  # the corridor half-width: -0.5 at the corridor edge
  speed_scale_kn: null       # the trawling speed: -0.5 at a standstill
observation: {clip: 5, along_track_scale_m: null, waypoint_distance_scale_m: 500}  # null: the track length
