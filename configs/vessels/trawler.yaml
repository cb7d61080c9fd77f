# Stern trawler of paper 004 (Kinaci, Sarioz, Goren, Sulus 2022, "The effect of azimuth thruster on the
# manoeuvring ability of a stern trawler in rough weather conditions"), Base Case (1): single shaft,
# propeller and rudder, bow azimuth thruster, towing a 40 t trawl at 3 kn / 88 rpm.
# Source tags: [T1] paper 004 Table 1; [P] paper 004 text/equation; [PH] ../shared/reference/physics.md;
# [YM] Yoshimura & Masumoto 2012 fishing-vessel regressions (physics.md section 3);
# [CL] Clarke 1983 added-mass regressions; ASSUMED = our assumption, not given by the paper.
name: trawler
description: Stern trawler, Lpp 78.6 m, 6500 t, 40 t trawl pull at 3 kn (paper 004)
water:
  density_kg_m3: 1025.0            # sea water
  kinematic_viscosity_m2_s: 1.19e-6  # sea water at 15 C (ITTC 2011)
hull:
  model: crossflow         # cubic MMG derivatives + cross-flow drag, finite for all (u, v, r) [PH s3]
  lpp_m: 78.6              # [T1]
  beam_m: 18.0             # [T1]
  draught_m: 6.4           # [T1] midship
  displacement_t: 6500.0   # [T1]
  block_coefficient: 0.738 # [T1]
  wetted_surface_m2: 2110.0  # [T1]
  x_g_m: 0.0               # ASSUMED: centre of gravity amidships
  yaw_gyradius_lpp: 0.25   # ASSUMED: k_zz = 0.25 Lpp
  added_mass:
    m_x: 0.01604           # ASSUMED: 0.05 m' (m' = 0.32077) [PH s3]
    m_y: 0.27234           # [CL] Y'_vdot = -pi (d/L)^2 (1 + 0.16 CB B/d - 5.1 (B/L)^2) = -0.02217, times L/d
    j_z: 0.011011          # [CL] N'_rdot = -pi (d/L)^2 (1/12 + 0.017 CB B/d - 0.33 B/L) = -0.000897, times L/d
  resistance:
    model: ittc1957        # [P] eq 5, viscous only at trawling speed
    form_factor: 0.41      # [T1]
    delta_cf: 0.0          # ASSUMED: roughness allowance not given; t is derived with the same value
  derivatives:             # [YM] with k = 2d/L = 0.1628, CB B/L = 0.1690
    X_vv: 0.0144           # 1.15 CB B/L - 0.18
    X_vr: 0.0              # ASSUMED: no fishing-vessel regression in [PH]; centripetal term carried by (m + m_y) v r
    X_rr: 0.0              # ASSUMED: as X_vr
    X_vvvv: -0.029         # -6.68 CB B/L + 1.1
    Y_v: -0.4924           # -(pi k/2 + 1.4 CB B/L)
    Y_r: 0.10054           # Y'_r - m'_x = 0.5 CB B/L = 0.0845, plus m'_x
    Y_vvv: -0.3278         # -0.185 L/B + 0.48
    Y_vvr: -0.75
    Y_vrr: -0.4075         # -(0.26 (1 - CB) L/B + 0.11)
    Y_rrr: -0.051
    N_v: -0.1628           # -k
    N_r: -0.0614           # -(0.54 k - k^2)
    N_vvv: -0.1508         # -(0.66 - 0.69 CB)
    N_vvr: -0.4980         # 1.55 CB B/L - 0.76
    N_vrr: -0.1838         # -0.075 (1 - CB) L/B - 0.098
    N_rrr: -0.0137         # 0.25 CB B/L - 0.056
  crossflow:
    quadrature_points: 10
    basis_degree: 2
propeller:
  chart: b_series_cubic_fit  # [P] third-order fit of the open-water curve; the full B-series is the reference
  diameter_m: 4.5          # [T1]
  pitch_ratio: 1.2         # [T1] at 0.7 R
  blade_area_ratio: 0.611  # [T1]
  blades: 4                # [T1]
  x_lpp: -0.48             # ASSUMED: x'_P [PH s4]
  wake:
    model: exponential     # [P] eq 11: w_P = w_P0 exp(-4 beta_P^2)
    w_p0: 0.319            # ASSUMED: 0.5 CB - 0.05 (Kijima-type regression) [PH s4]
    k1: -4.0               # [P] eq 11
  thrust_deduction:        # derived from the self-propulsion condition (1 - t) T = R_T + F_trawl [P s2.3]
    speed_kn: 3.0
    rpm: 88.0
    pull_t: 40.0
  rpm_max: 100.0           # ASSUMED: engine MCR 4000 kW at 100 rpm [PH s4]
  rpm_rate_rpm_s: 10.0     # paper 003: rpm command rate limit 10 rpm/s
rudder:
  model: inoue1981         # [P] eq 6-14
  area_m2: 16.0            # [T1]
  height_m: 4.6            # ASSUMED [PH s5]
  x_lpp: -0.5              # ASSUMED: x_R = -0.5 Lpp
  a_h: 0.31256             # [P] eq 7: 0.62 (CB - 0.6) + 0.227
  w_r0: 0.319              # ASSUMED: w_R0 = w_P0
  k2_port: 1.065           # [P] eq 9; used for delta < 0 (rudder to port) behind a right-handed propeller
  k2_starboard: 0.935      # [P] eq 9; used for delta >= 0
  k3: 0.45                 # [P] eq 14
  cs0: 0.5                 # [P] eq 14
  delta0_deg: 0.0          # ASSUMED
  max_angle_deg: 35.0      # [P] section 4
  rate_deg_s: 2.32         # ASSUMED: IMO rudder rate
thruster:
  model: azimuth           # 1200 kW bow azimuth thruster, 360 deg [P s4.2]
  x_lpp: 0.40              # ASSUMED: forebody
  y_m: 0.0                 # ASSUMED: centreline
  nominal:                 # ASSUMED ducted 2.0 m unit: DNV-ST-0111 gives 204.9 kN, matching the paper's 205 kN
    diameter_m: 2.0
    power_kw: 1200.0       # [P]
    eta1: 1200.0           # DNV-ST-0111, ducted
    eta2: 1.0
    eta_m: 0.93
  loss_factors:            # multiply to 175/205: the paper's effective 175 kN [P s7]
    misc: 0.90             # DNV-ST-0111 beta_misc (thruster-hull interaction)
    ventilation_current: 0.94875  # ASSUMED remainder: 175 / (204.95 * 0.9)
  slew_rate_deg_s: 12.0    # ASSUMED
  time_constant_s: 5.0     # ASSUMED
  supply:                  # ASSUMED (physics.md section 10): fed from a shaft generator (PTO) on the main engine
    source: pto            # the engine carries the thruster: its load = propeller + PTO torque
    capacity_kw: 1500.0    # ASSUMED: PTO sized above the thruster's full demand (1200 / 0.89 = 1348 kW)
    efficiency: 0.89       # ASSUMED: generator 0.96 x frequency converter 0.97 x thruster motor 0.955
    engine_reserve: 0.05   # ASSUMED: the PMS leaves 5 % of the engine's rated torque to its governor
trawl:                     # ship/trawl.py; physics.md s7 (a pull with a direction, from a stern towing point)
  model: towed_gear        # ASSUMED: a gear with mass towed through the water on an elastic warp (issue 9 items 1-2);
                           # 'taut' (massless gear, taut warp: the MPC's smooth form) and 'constant_pull' [P] selectable
  pull_t: 40.0             # [P] gear drag at the reference speed through the water
  warp_length_m: 500.0     # ASSUMED: horizontal warp out; scope 2.5-4 x depth on rough ground (FAO/ICAR trawl
                           # course, unit 11.2.5): fishing at 125-200 m
  tow_point_x_lpp: -0.5    # ASSUMED: stern
  reference_speed_kn: 3.0  # [P] the 40 t is the pull at 3 kn trawling speed
  pull_speed_exponent: 2.0 # ASSUMED: gear drag quadratic in the gear's speed through the water
  gear_mass_t: 30.0        # ASSUMED: "tens of tonnes" (issue 9): doors 2 x 4 t, ground gear and bridles 8 t, net 6 t,
                           # catch 8 t, in air
  gear_added_mass_t: 25.0  # ASSUMED: doors 2 x 6.5 t (flat plate rho pi/4 c^2 b, c 2.5 m, b 4 m, x sin^2 35 deg angle
                           # of attack) + the catch's own volume of water (8 t) + water entrained by the netting (4 t)
  warp_axial_stiffness_MN: 70.0   # ASSUMED: EA of two 28 mm 6x36 IWRC steel warps: 0.58 (fill) x pi/4 d^2 x 100 GPa
                                  # = 36 MN each; k_w = EA / L = 140 kN/m, warp-gear eigenfrequency 1.5 rad/s
  warp_weight_in_water_N_m: 53.0  # ASSUMED: the two warps, 3.1 kg/m each in air, x (1 - 1025/7850) in water: the
                                  # catenary sag takes up 0.1 m at 40 t, 10 m at 4 t
environment_loads:          # physics.md section 8
  windage:
    air_density_kg_m3: 1.226
    frontal_area_m2: 375.0       # [T1] "frontal wind area"
    lateral_area_m2: 1160.7      # [T1] "transverse wind area" (the lateral projection)
    lateral_centroid_x_m: 5.0    # ASSUMED: x_L,air, forward superstructure
    length_overall_m: 87.53      # [T1]
    superstructure_lateral_area_m2: 400.0  # ASSUMED: Isherwood A_SS (forward deckhouse and wheelhouse)
    lateral_perimeter_m: 150.0   # ASSUMED: Isherwood S (87.5 m length + 2 x 13 m mean height + superstructure steps)
    centroid_from_bow_m: 38.8    # ASSUMED: Isherwood C, consistent with x_L,air = +5 m
    mast_groups: 2               # ASSUMED: Isherwood M
    blendermann:                 # Blendermann 1994, fishing vessel row
      cd_t: 0.95
      cd_l_af: 0.70
      delta: 0.40
      kappa: 1.1
  wave_drift:
    length_os_m: 80.0            # ASSUMED: Los
    x_los_m: 0.0                 # ASSUMED
    bow_angle_rad: 0.40          # ASSUMED
    waterplane_area_aft_m2: 636.7  # ASSUMED: 0.9 (Lpp/2) B
  current_load:
    lateral_area_factor: 0.97    # ASSUMED: A_L,c = 0.97 Lpp T
    x_lc_m: 0.0                  # ASSUMED
engine:                     # ASSUMED (physics.md section 4): rated shaft torque 4000 kW / (2 pi 100/60) = 382 kNm
  mcr_kw: 4000.0
  rated_rpm: 100.0
  mode: constant_rpm        # PI governor on rpm (paper 003); also constant_torque, constant_power, ideal (paper 000)
  shaft_inertia_kgm2: 30000.0  # ASSUMED: engine, gearing, shaft, 4.5 m propeller and entrained water
  torque_limit:             # ASSUMED torque-limiter envelope (n/n_rated, Q_max/Q_rated): 10 % overload range
    - [0.0, 0.5]
    - [0.6, 0.8]
    - [0.85, 1.1]
    - [1.1, 1.1]
  governor:
    time_constant_s: 1.0    # ASSUMED
    integral_time_s: 2.0    # ASSUMED
  reversible: false         # fixed-pitch propeller on a non-reversing drive
approach:
  speed_kn: 3.0            # [P]
  rpm: 88.0                # [P]
  trawl: true
integration:
  substep_s: 0.25
  control_interval_s: 1.0
