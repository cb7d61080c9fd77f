# Paper 004 section 7 (Fig 17): BF 6 wind, waves and the table's 0.75 m/s current, all from the
# starboard beam, DNV-ST-0111 loads (current as a load, as the paper does), 88 rpm, 40 t pull along -x.
name: paper_combined_bf6
description: BF 6 wind + waves + current from the beam, paper 004 Fig 17
vessel: trawler
beaufort: 6
wind: {enabled: true, from_deg: 90, model: dnv, gusts: false}
waves: {enabled: true, from_deg: 90}
current: {enabled: true, from_deg: 90, treatment: load}
trawl: {model: constant_pull}
heading_deg: 0
duration_s: 180
thruster_supply: outside  # paper 004 gives the thruster's rating, not its supply
