# Mirror pairs (agents.mirror; issue 19: port and starboard within 15 % of each other in RMS and over-rated time):
# the straight 1,500 m line north, BF 6-9, the weather on the starboard bow, beam and quarter and each mirrored to
# port (every angle a -> -a about the track). A mirrored direction's episodes start mirrored too (the seed's offset
# and heading offset negated), so each seed's two episodes are mirror images: the ship is symmetric to within its
# propeller, and a controller that scores differently on the two sides has learnt one side better. mirror.csv and
# the table's last section compare them.
name: mirror
description: "the straight 1,500 m haul, BF 6-9, weather on the bow, beam and quarter of either side, mirrored starts"
env: trackkeeping
scenarios: [bf6, bf7, bf8, bf9]
directions:
  starboard_bow: {wind_deg: 45, waves_deg: 15, current_deg: 45}
  port_bow: {wind_deg: 315, waves_deg: 345, current_deg: 315, mirror_of: starboard_bow}
  starboard_beam: {wind_deg: 90, waves_deg: 90, current_deg: 90}
  port_beam: {wind_deg: 270, waves_deg: 270, current_deg: 270, mirror_of: starboard_beam}
  starboard_quarter: {wind_deg: 135, waves_deg: 105, current_deg: 90}
  port_quarter: {wind_deg: 225, waves_deg: 255, current_deg: 270, mirror_of: starboard_quarter}
seeds: [710000, 710001]   # held out: never a training (ships 0..n_envs-1), validation (900000+) or default-suite seed
duration_s: null
settle_s: 60
steady_s: 300
max_batch: 64
