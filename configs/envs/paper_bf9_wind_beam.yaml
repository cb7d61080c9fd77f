# trawlgym/TrackKeeping-PaperWindBF9-v0: paper 004 section 6.1 (Fig 12-13): BF 9 mean wind (24.4 m/s, no gusts)
# from the starboard beam, the paper's 40 t pull along -x; the ship starts on the track; 180 s.
name: paper_bf9_wind_beam
description: Paper 004 Fig 12-13, BF 9 beam wind
weather: {scenarios: [paper_bf9_wind_beam], random_directions: false}
initial: {cross_track_m: 0, heading_deg: 0, settled: false}  # the paper's runs: weather switched on at t = 0
time_limit_s: 180  # the paper's runs last 180 s (scenario duration_s): a fixed-duration run, success = on the line and on schedule at 180 s
task: {reference: ship, speed: log}  # the paper scores the ship with its surge log, and its constant pull moves no gear
