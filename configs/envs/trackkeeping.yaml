# trawlgym/TrackKeeping-v0: keep an 800 m straight trawl line at 3 kn (the vessel's trawling speed) with
# the 40 t trawl on, in Beaufort 6-9 (one of configs/scenarios/bf6..bf9 per episode, gusty NPD wind,
# waves, 0.75 m/s current), wind, waves and current from random directions each episode.
# Every key not given takes its default (envs/config.py); this file shows the main ones.
name: trackkeeping
description: Straight 1500 m trawl line (3 warp lengths), BF 6-9, random directions
vessel: null                 # null: the scenarios' (trawler); a name in configs/vessels/ or a vessel .yaml replaces it
weather:
  scenarios: [bf6, bf7, bf8, bf9]
  random_directions: true
  wave_spread_deg: 30        # waves from the wind direction +- 30 deg
  gust_components: 200       # harmonics per ship (ship.gusts default)
track: {kind: straight, length_m: 1500, course_deg: 0}  # 3 warp lengths: the gear answers over one (issue 17)
corridor_half_width_lpp: 2.0 # terminate beyond 2 L (157 m) off the track
# time_limit_s not set: per episode, the time of 800 m at (1 - speed_margin) x 3 kn = 2.25 kn through the water in
# the episode's current (423-1964 s with 0.75 m/s); success: |e| <= 25 m at the end, on time, never out of the corridor
speed_margin: 0.25
success_cross_track_m: 25
actions: {rpm_range: [76, 100], thruster: true, thruster_deadband: 0.02}
initial: {cross_track_m: 20, heading_deg: 10, settled: true}  # settled in the mean weather (ship.trim)
reward:                      # envs/rewards.py: a step on schedule on the line at 3 kn through the water pays 1
  weights: {progress: 1.0, cross_track: 0.5, heading: 0.0, speed: 0.5, rudder: 0.05, rpm: 0.05, thruster: 0.02, corridor_exit: 50.0}
  cross_track_scale_m: null  # the corridor half-width: -0.5 at the corridor edge
  speed_scale_kn: null       # the trawling speed: -0.5 at a standstill
observation: {clip: 5, along_track_scale_m: null, waypoint_distance_scale_m: 500}  # null: the track length
