# Paper 004 section 6.1 (Fig 12, 13): BF 9 mean wind (24.4 m/s) from the starboard beam, DNV-ST-0111,
# 88 rpm, 3 kn, 40 t pull along -x (the paper's form), no gusts, no waves, no current.
name: paper_bf9_wind_beam
description: BF 9 beam wind only, paper 004 Fig 12-13
vessel: trawler
beaufort: 9
wind: {enabled: true, from_deg: 90, model: dnv, gusts: false}
trawl: {model: constant_pull}
heading_deg: 0
duration_s: 180
thruster_supply: outside  # paper 004 gives the thruster's rating, not its supply
