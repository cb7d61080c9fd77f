# trawlgym/TrackKeeping-PaperCombinedBF8-v0: paper 004 section 7 (Fig 17) conditions as a track-keeping task:
# BF 8 wind (no gusts), waves and 0.75 m/s current all from the starboard beam, current as a load and the
# 40 t pull along -x (the paper's treatment, configs/scenarios/paper_combined_bf8.yaml). The ship starts on the
# track on course; the paper's runs last 180 s (the scenario's duration, the time limit here).
name: paper_combined_bf8
description: Paper 004 Fig 17, BF 8 combined beam weather
weather: {scenarios: [paper_combined_bf8], random_directions: false}
initial: {cross_track_m: 0, heading_deg: 0, settled: false}  # the paper's runs: weather switched on at t = 0
time_limit_s: 180  # the paper's runs last 180 s (scenario duration_s): a fixed-duration run, success = on the line and on schedule at 180 s
task: {reference: ship, speed: log}  # the paper scores the ship with its surge log, and its constant pull moves no gear
