# Paper 004 section 6.2 (Fig 14, 15): a 3 kn uniform current from the starboard beam, applied as the
# DNV-ST-0111 current load of eq 19 (the paper's treatment), 88 rpm, 40 t pull along -x.
name: paper_current_3kn_beam
description: 3 kn beam current as a load, paper 004 Fig 14-15
vessel: trawler
current: {enabled: true, speed_ms: 1.5432, from_deg: 90, treatment: load}
trawl: {model: constant_pull}
heading_deg: 0
duration_s: 180
thruster_supply: outside  # paper 004 gives the thruster's rating, not its supply
