# NASA/Army/MIT Active Twist Rotor (ATR), the rotor of the active twist paper (seeds/001):
# four-bladed, fully articulated, tested in the NASA Langley Transonic Dynamics Tunnel (heavy
# gas).  Provenance tags (docs/active_twist.md Sec. 4 lists every value with its source):
#   [P]   the active twist paper (seeds/001), by section: Sec. 3.1 and the captions of Figs. 6-7,
#         9-11 (trim), Sec. 4.1 (test-stand pitch-flap coupling 0.5, flap up / leading edge
#         down), Sec. 4.3 (chordwise c.g. 18 % chord, shear centre 30 % chord, reference line
#         25 % chord; Table 1).
#   [W01] Wilbur, Mirick, Yeager, Langston, Cesnik & Shin, "Vibratory loads reduction testing of
#         the NASA/Army/MIT active twist rotor", AHS 57th Annual Forum 2001 (journal version JAHS
#         2002): ABSTRACT ONLY (the copy the search tool holds): four-bladed, aeroelastically
#         scaled, heavy-gas medium of the Transonic Dynamics Tunnel.
#   [CSH] Cesnik, Shin & Hagood, "Development of an Active Twist Rotor for Wind-Tunnel Testing",
#         final report NLPN 97-310 (NTRS 20000004379): TITLE PAGE AND SUMMARY ONLY (the copy the
#         search tool holds): a fully articulated four-blade active twist rotor.
#   [L]   a value as recalled from the ATR literature (Wilbur et al. 2002, [CSH], Cesnik & Shin
#         2001) by the author of this case, NOT found in any copy available here (searched
#         2026-12-15: the stored copies hold only the openings of those papers): an ASSUMPTION
#         until it is checked against the papers' tables.
#   [A]   an assumption of this case.
# The cross-section (blade.section) is an assumed layout consistent with the public
# descriptions (NACA 0012 D-spar of E-glass with two AFC layers at 45 deg in each spar skin,
# E-glass web and aft skin) [A]; its two non-structural masses are CALIBRATED so that the
# section has the mass per length 0.71 kg/m [L] and the paper's c.g. at 18 % chord [P] -- not a
# validation.  The blade table below is the analysis of that section
# (structure/active_section.py, about the 25 % chord reference line; tests/test_twist_rotor.py
# checks the two agree).
schema_version: 1
name: atr
description: NASA/Army/MIT Active Twist Rotor (wind-tunnel model), integral twist actuation
rotor:
  blades: 4                  # [P] abstract, Sec. 3.1 (Fig. 4); [W01]; [CSH]
  radius_m: 1.397            # 55 in [L]
  tip_speed_m_s: 100.58      # 687.5 rpm [L] x 1.397 m
  # fully articulated [P] abstract, [CSH]; coincident flap/lag hinges at 3 in [A] (ARES test
  # stand); pitch-flap coupling 0.5 of the test stand [P] Sec. 4.1 (flap up, leading edge down)
  hub: {type: articulated, offset: 0.0545, pitch_flap_coupling: 0.5}
  precone_deg: 0.0           # [A]
  twist_deg: -10.0           # linear, root to tip [L]
  chord_over_R: 0.077094     # 4.24 in [L] / 55 in [L] = 0.1077 m / 1.397 m
  solidity: 0.098159         # 4 c / (pi R) from the two above
  lock_number: 8.81549       # rho a c R^4 / I_b = 3 rho a c R / m0 (I_b = m0 R^3/3) from rho,
                             # a, c, R, m0 here (was 8.82, rounded: its forces in N were
                             # 5e-4 above C_T rho pi R^2 (Omega R)^2, tests/test_ibc.py)
  tip_mach: 0.6              # [L] (heavy gas R-134a; consistent with 100.6 m/s, see docs)
  root_cutout: 0.24          # [A]
blade:
  elements: 10
  m0_kg_per_m: 0.71          # [L]; the nondimensional mass scale
  # SI properties from the analysis of blade.section (uniform along the blade [A]); about the
  # 25 % chord reference line [P] Sec. 4.3: K22 flap EI, K33 lag EI, K55 GJ (N m^2), K11 EA
  # (N), K13 extension-lag and K15 extension-twist couplings (N m), K35 lag-twist (N m^2), eg
  # the c.g. ahead of the reference (m; 18 % chord), km1_sq / km2_sq mass radii of gyration
  # (m^2)
  table:
    units: SI
    r: [0.0545, 1.0]
    mass: [0.71006, 0.71006]
    K22: [38.561, 38.561]
    K33: [700.52, 700.52]
    K55: [48.202, 48.202]
    K25: [0.0, 0.0]
    K35: [1.5368, 1.5368]
    K11: [1305200.0, 1305200.0]
    K13: [7273.7, 7273.7]
    K15: [762.09, 762.09]
    km1_sq: [9.4713e-06, 9.4713e-06]
    km2_sq: [0.00058379, 0.00058379]
    eg: [0.0075383, 0.0075383]
  section:
    materials:
      # woven E-glass/epoxy [A]
      eglass: {E1_Pa: 21.7e9, E2_Pa: 21.7e9, G12_Pa: 3.8e9, nu12: 0.13, density_kg_m3: 1870}
      # active fibre composite with interdigitated electrodes, all [L] (recalled as Cesnik &
      # Shin 2001's ply data, not verified): E1 30.2 GPa, E2 14.9 GPa, G12 5.13 GPa, nu12
      # 0.454, d11 381 pm/V, d12 -160 pm/V, electrode spacing 1.143 mm (0.045 in); density [A]
      afc: {E1_Pa: 30.2e9, E2_Pa: 14.9e9, G12_Pa: 5.13e9, nu12: 0.454, density_kg_m3: 4060,
            d11_m_V: 381.0e-12, d12_m_V: -160.0e-12, electrode_spacing_m: 1.143e-3}
    plies:                   # thicknesses and angles [A]; angles from x1 toward the wall
      nose:                  # direction, walls listed counter-clockwise
        - {material: eglass, thickness_m: 0.114e-3, angle_deg: 0}
        - {material: eglass, thickness_m: 0.114e-3, angle_deg: 45}
        - {material: eglass, thickness_m: 0.114e-3, angle_deg: 45}
        - {material: eglass, thickness_m: 0.114e-3, angle_deg: 0}
      spar_active:           # aft of 8 % chord in the D-spar: two AFC layers at 45 deg
        - {material: eglass, thickness_m: 0.114e-3, angle_deg: 0}
        - {material: afc, thickness_m: 0.2e-3, angle_deg: 45}
        - {material: afc, thickness_m: 0.2e-3, angle_deg: 45}
        - {material: eglass, thickness_m: 0.114e-3, angle_deg: 0}
      web:
        - {material: eglass, thickness_m: 0.456e-3, angle_deg: 45}
      aft_skin:
        - {material: eglass, thickness_m: 0.114e-3, angle_deg: 45}
    # NACA 0012 [L] wall mid-line (m): y = (0.25 - x/c) c toward the leading edge, z up; point 0
    # the leading edge, then the upper and lower D-spar surfaces to the web at 45 % chord,
    # the aft upper surface, the trailing edge, the aft lower surface
    points: [
            [0.026925, 0.0],
      [0.0267177, 0.000825991],
      [0.0260993, 0.00161614],
      [0.0250804, 0.00236482],
      [0.0236785, 0.00306545],
      [0.0219174, 0.0037111],
      [0.0198275, 0.00429508],
      [0.0174443, 0.00481166],
      [0.0148088, 0.00525664],
      [0.0119659, 0.00562782],
      [0.00896433, 0.00592528],
      [0.00585548, 0.00615141],
      [0.0026925, 0.00631082],
      [-0.000470476, 0.00641001],
      [-0.00357933, 0.00645699],
      [-0.00658088, 0.00646081],
      [-0.00942375, 0.00643107],
      [-0.0120593, 0.00637747],
      [-0.0144425, 0.00630939],
      [-0.0165324, 0.00623558],
      [-0.0182935, 0.00616385],
      [-0.0196954, 0.00610086],
      [-0.0207143, 0.00605196],
      [-0.0213327, 0.00602103],
      [-0.02154, 0.00601045],
      [0.0267177, -0.000825991],
      [0.0260993, -0.00161614],
      [0.0250804, -0.00236482],
      [0.0236785, -0.00306545],
      [0.0219174, -0.0037111],
      [0.0198275, -0.00429508],
      [0.0174443, -0.00481166],
      [0.0148088, -0.00525664],
      [0.0119659, -0.00562782],
      [0.00896433, -0.00592528],
      [0.00585548, -0.00615141],
      [0.0026925, -0.00631082],
      [-0.000470476, -0.00641001],
      [-0.00357933, -0.00645699],
      [-0.00658088, -0.00646081],
      [-0.00942375, -0.00643107],
      [-0.0120593, -0.00637747],
      [-0.0144425, -0.00630939],
      [-0.0165324, -0.00623558],
      [-0.0182935, -0.00616385],
      [-0.0196954, -0.00610086],
      [-0.0207143, -0.00605196],
      [-0.0213327, -0.00602103],
      [-0.02154, -0.00601045],
      [-0.026925, 0.00570167],
      [-0.03231, 0.00533376],
      [-0.037695, 0.00491475],
      [-0.04308, 0.0044507],
      [-0.048465, 0.00394603],
      [-0.05385, 0.00340365],
      [-0.059235, 0.0028251],
      [-0.06462, 0.00221061],
      [-0.070005, 0.00155919],
      [-0.07539, 0.000868664],
      [-0.080775, 0.0],
      [-0.026925, -0.00570167],
      [-0.03231, -0.00533376],
      [-0.037695, -0.00491475],
      [-0.04308, -0.0044507],
      [-0.048465, -0.00394603],
      [-0.05385, -0.00340365],
      [-0.059235, -0.0028251],
      [-0.06462, -0.00221061],
      [-0.070005, -0.00155919],
      [-0.07539, -0.000868664]]
    cells: [                 # D-spar, aft cell (counter-clockwise)
            [48, 47, 46, 45, 44, 43, 42, 41, 40, 39, 38, 37, 36, 35, 34, 33, 32, 31, 30, 29, 28, 27, 26, 25, 0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17, 18, 19, 20, 21, 22, 23, 24],
      [24, 49, 50, 51, 52, 53, 54, 55, 56, 57, 58, 59, 69, 68, 67, 66, 65, 64, 63, 62, 61, 60, 48]]
    walls: [
            {between: [48, 47], plies: spar_active},
      {between: [47, 46], plies: spar_active},
      {between: [46, 45], plies: spar_active},
      {between: [45, 44], plies: spar_active},
      {between: [44, 43], plies: spar_active},
      {between: [43, 42], plies: spar_active},
      {between: [42, 41], plies: spar_active},
      {between: [41, 40], plies: spar_active},
      {between: [40, 39], plies: spar_active},
      {between: [39, 38], plies: spar_active},
      {between: [38, 37], plies: spar_active},
      {between: [37, 36], plies: spar_active},
      {between: [36, 35], plies: spar_active},
      {between: [35, 34], plies: spar_active},
      {between: [34, 33], plies: spar_active},
      {between: [33, 32], plies: spar_active},
      {between: [32, 31], plies: spar_active},
      {between: [31, 30], plies: nose},
      {between: [30, 29], plies: nose},
      {between: [29, 28], plies: nose},
      {between: [28, 27], plies: nose},
      {between: [27, 26], plies: nose},
      {between: [26, 25], plies: nose},
      {between: [25, 0], plies: nose},
      {between: [0, 1], plies: nose},
      {between: [1, 2], plies: nose},
      {between: [2, 3], plies: nose},
      {between: [3, 4], plies: nose},
      {between: [4, 5], plies: nose},
      {between: [5, 6], plies: nose},
      {between: [6, 7], plies: nose},
      {between: [7, 8], plies: spar_active},
      {between: [8, 9], plies: spar_active},
      {between: [9, 10], plies: spar_active},
      {between: [10, 11], plies: spar_active},
      {between: [11, 12], plies: spar_active},
      {between: [12, 13], plies: spar_active},
      {between: [13, 14], plies: spar_active},
      {between: [14, 15], plies: spar_active},
      {between: [15, 16], plies: spar_active},
      {between: [16, 17], plies: spar_active},
      {between: [17, 18], plies: spar_active},
      {between: [18, 19], plies: spar_active},
      {between: [19, 20], plies: spar_active},
      {between: [20, 21], plies: spar_active},
      {between: [21, 22], plies: spar_active},
      {between: [22, 23], plies: spar_active},
      {between: [23, 24], plies: spar_active},
      {between: [24, 48], plies: web},
      {between: [24, 49], plies: aft_skin},
      {between: [49, 50], plies: aft_skin},
      {between: [50, 51], plies: aft_skin},
      {between: [51, 52], plies: aft_skin},
      {between: [52, 53], plies: aft_skin},
      {between: [53, 54], plies: aft_skin},
      {between: [54, 55], plies: aft_skin},
      {between: [55, 56], plies: aft_skin},
      {between: [56, 57], plies: aft_skin},
      {between: [57, 58], plies: aft_skin},
      {between: [58, 59], plies: aft_skin},
      {between: [59, 69], plies: aft_skin},
      {between: [69, 68], plies: aft_skin},
      {between: [68, 67], plies: aft_skin},
      {between: [67, 66], plies: aft_skin},
      {between: [66, 65], plies: aft_skin},
      {between: [65, 64], plies: aft_skin},
      {between: [64, 63], plies: aft_skin},
      {between: [63, 62], plies: aft_skin},
      {between: [62, 61], plies: aft_skin},
      {between: [61, 60], plies: aft_skin},
      {between: [60, 48], plies: aft_skin}]
    masses:                  # calibrated (see the header) [A]
      - {y_m: 0.025848, z_m: 0.0, kg_per_m: 0.3678}     # leading-edge ballast at 1 % chord
      - {y_m: -0.02154, z_m: 0.0, kg_per_m: 0.1273}    # core, adhesive, leads at 45 % chord
  active_twist:              # AFC region 0.30-0.98 R [L]; torque from blade.section
    start: 0.30
    end: 0.98
# NACA 0012 [L]; the coefficients (lift slope, drag polar) [A]
airfoil: {c0: 0.0, c1: 5.73, d0: 0.008, d1: 0.0, d2: 0.2, f0: 0.0, f1: 0.0}
flight:
  # the paper's trim of Figs. 6-7, 9-11 and Table 1 [P] (captions): mu = 0.140, alpha_s =
  # -1 deg, C_T = 0.0066 (its Sec. 3.1 text also names mu = 0.333, alpha_s = -6 deg: an
  # inconsistency, docs/active_twist.md).  The paper's alpha_s is negative for a forward shaft
  # tilt; here alpha_s is positive nose down (docs/conventions.md), so alpha_s = +1 deg.
  mu: 0.140
  CT: 0.0066
  density_kg_m3: 2.42        # heavy gas (R-134a) test medium [L] (0.0047 slug/ft^3)
  inflow: drees
  trim: wind-tunnel
  controls_deg: {theta_75: 6.0, alpha_s: 1.0}
analysis:
  # 10 torsion modes [A]: 2 under-resolved the twist of the actuator end torques by 7 %, 10 are
  # within 0.5 % of 20 (docs/validation.md Sec. 4.4)
  modes: {flap: 4, lag: 2, torsion: 10}
  time_elements: 8
  # with --inflow peters-he: 6 harmonics x 6 radial functions per harmonic [A] (the paper used
  # Peters-He; its state counts are not given), chosen by convergence: the 4P baseline
  # 4.8 / 7.6 / 11.1 N, magnitude within 2 % of 10 x 10 (the former 4 x 3 gave 25.3 N against
  # the converged 14.0-14.5 N; Drees 0.25 / 1.48 / 1.42 N; docs/validation.md Sec. 4.5)
  peters_he: {harmonics: 6, radial: 6}
