# Paper 004 section 6.3 (Fig 16): BF 9 mean wave drift (Hs 7.4 m, Tp 10.5 s) from the starboard beam,
# DNV-ST-0111 Level 1, 88 rpm, 40 t pull along -x.
name: paper_bf9_waves_beam
description: BF 9 beam waves (mean drift) only, paper 004 Fig 16
vessel: trawler
beaufort: 9
waves: {enabled: true, from_deg: 90}
trawl: {model: constant_pull}
heading_deg: 0
duration_s: 180
thruster_supply: outside  # paper 004 gives the thruster's rating, not its supply
