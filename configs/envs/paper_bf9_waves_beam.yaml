# trawlgym/TrackKeeping-PaperWavesBF9-v0: paper 004 section 6.3 (Fig 16): BF 9 mean wave drift (Hs 7.4 m,
# Tp 10.5 s) from the starboard beam, the paper's 40 t pull along -x; the ship starts on the track; 180 s.
name: paper_bf9_waves_beam
description: Paper 004 Fig 16, BF 9 beam waves
weather: {scenarios: [paper_bf9_waves_beam], random_directions: false}
initial: {cross_track_m: 0, heading_deg: 0, settled: false}  # the paper's runs: weather switched on at t = 0
time_limit_s: 180  # the paper's runs last 180 s (scenario duration_s): a fixed-duration run, success = on the line and on schedule at 180 s
task: {reference: ship, speed: log}  # the paper scores the ship with its surge log, and its constant pull moves no gear
