# The default comparison (issue 17 item 6): a trawler's day. The gear (the net) is the task: its cross-track and its
# speed through the water, on hauls of three warp lengths (the gear answers a move of the ship over about one,
# 500 m / 1.54 m/s = 5 min), with a 60 deg turn each way, weather from both sides, waves 30 deg off the wind. Three
# conditions (one vector env holds one track; agents/suite.py), one table:
#   haul             the straight 1,500 m line, BF 6-9, weather on the port bow and the starboard quarter
#   turn_starboard   900 m, 60 deg to starboard, 700 m; BF 7 and 9, weather on the port beam
#   turn_port        900 m, 60 deg to port, 700 m; BF 7 and 9, weather on the starboard bow
# Directions are where the weather comes FROM, degrees clockwise from north, the first leg running north. One seed, held out (700000)
# (initial offset and heading, gusts): 12 episodes per controller, the same for every controller (paired), so the
# main job stays near 10 minutes on 2 cores; the table's 95 % intervals say what one seed per case buys.
name: default
description: "A trawler's day: the gear's track at the trawl speed on 1,500 m hauls and 60 deg turns both ways, BF 6-9"
parts:
  - day/haul
  - day/turn_starboard
  - day/turn_port
