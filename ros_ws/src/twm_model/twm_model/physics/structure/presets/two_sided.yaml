# Two-sided prototype (thesis 3.1.4): the symmetric stator of one_sided.yaml (same geometry, 18 active
# sectors per ring, no sensor) pressed between two identical rotors; here the stator rotates (on the shaft)
# and the rotors are stationary. The nonlinear model doubles the stator's modal contact force (5.11/5.12).
# Units: SI, the unit is in every key; lip heights in inches as in the thesis. z = 0 is the stator's
# mid-plane (symmetric stator) and the rotor's flange mid-plane; z points from the stator to the rotor.
# `python -m twm_model.reports.fit_geometry` prints each constraint and the value this file achieves.
schema: twm-motor-preset/1
name: two_sided
description: >-
  Two-sided prototype: symmetric bimorph stator, all 18 sectors per ring active (no sensor), two identical
  rotors of the 0.170-0.190 in array, 258 N preload.
n_waves: 9
two_sided: true
reference_temperature_k: 303.15
rayleigh_ritz:
  n_out_of_plane: 30
  n_in_plane: 10

stator:
  # The one_sided.yaml stator, shared by the one- and two-sided motors (3.1.4).
  # The sections below are the a-priori track (fitted to Table 5.4 f_R-R, Table 3.4 C and k_eff; the rings,
  # moved inward of the teeth "away from the radius of maximum deflection" (3.1.3), reach 35.3 mm with
  # 2.32 mm x 2.0 mm "blocky" (5.3.1) teeth); the `calibration` block at the end gives the calibrated track
  # (structure/dimensions.py names every dimension the thesis does not give).
  rr_inner_m: 0.0120             # clamp radius: outer step of the "multi-stepped" hub (judgement; the hub
                                 # is at a common node of the B0,n modes, 3.1.3)
  segments:
    - name: hub                  # bolted at three points (one-sided) / press-fit on the shaft (two-sided)
      r_in_m: 0.003175           # 1/4 in shaft (3.1.4)
      r_out_m: 0.0120
      layers:
        - {material: phosphor_bronze_544, z_bottom_m: -0.0030, z_top_m: 0.0030}
    - name: web                  # thinner step between hub and plate (judgement, 2 mm; 1-3 mm would move
      r_in_m: 0.0120             # f_R-R by < 1 %, as the hub's "relatively insensitive" B0,n modes of 3.1.3,
      r_out_m: 0.026649          # but k_eff by +2/-4 %; the clamp radius 10-14 mm: < 0.1 %)
      layers:
        - {material: phosphor_bronze_544, z_bottom_m: -0.0010, z_top_m: 0.0010}
    - name: plate_piezo          # plate thickness 2.948 mm fitted to Table 5.4 f_R-R (28.935 kHz)
      r_in_m: 0.026649           # piezo inner radius fitted to the Table 3.4 capacitances
      r_out_m: 0.035268          # piezo outer radius = tooth inner radius - 20 mil gap (3.1.6)
      layers:
        - {material: phosphor_bronze_544, z_bottom_m: -0.001474, z_top_m: 0.001474}
        - {material: pzt4, z_bottom_m: -0.001974, z_top_m: -0.001474, piezo_ring: lower}   # 0.5 mm (3.1.3)
        - {material: pzt4, z_bottom_m: 0.001474, z_top_m: 0.001974, piezo_ring: upper}
    - name: plate_teeth
      r_in_m: 0.035268
      r_out_m: 0.0381            # 3 in diameter (3.1.3)
      layers:
        - {material: phosphor_bronze_544, z_bottom_m: -0.001474, z_top_m: 0.001474}
  teeth:
    - count: 72                  # rectangular, "blocky" teeth at the outer radius, both faces (3.1.3, 5.3.1)
      material: phosphor_bronze_544
      z_base_m: 0.001474
      z_tip_m: 0.003474         # height 2.0 mm (judgement)
      r_base_in_m: 0.035776      # radial width 2.324 mm fitted to the Table 3.4 k_eff (one- and two-sided): it
      r_base_out_m: 0.0381       # places the piezo rings, which end 20 mil inside the teeth (3.1.6)
      r_tip_in_m: 0.035776
      r_tip_out_m: 0.0381
      slit_width_m: 0.0008       # judgement (~25 % of the 3.2 mm pitch)
    - count: 72
      material: phosphor_bronze_544
      z_base_m: -0.001474
      z_tip_m: -0.003474
      r_base_in_m: 0.035776
      r_base_out_m: 0.0381
      r_tip_in_m: 0.035776
      r_tip_out_m: 0.0381
      slit_width_m: 0.0008
  piezo_rings:
    # both rings bonded with the segmented electrode facing out (3.1.6)
    - {name: lower, poling: 1, electrode_face: bottom}
    - {name: upper, poling: -1, electrode_face: top}
  electrodes:
    layout: bimorph              # 18 half-wave sectors per ring, rings offset by half a sector (3.1.3)
    lower_ring: lower
    upper_ring: upper
    # no sensor electrode: all eighteen sectors on either side are actuated (3.1.4)
    etch_line_width_m: 0.0010    # 3.1.6
  modal:
    f_ideal_hz: 29366.0          # Table 5.4 (29.398/29.569 kHz at 20 C, -0.4 %)
    delta_f_hz: 170.0            # Table 5.4
    mode_rotation_wavelengths: 0.0625   # lambda/16 (Table 3.5)
    temp_coeff_per_k: -5.0e-4    # steeper than the USR60's -0.4 %/10 K: the piezo-heavy symmetric stator is
                                 # "more temperature dependent" (3.2.1, Fig. 3.22, no number legible); placeholder
    f_rr_thesis_hz: 28935.0      # Table 5.4 Rayleigh-Ritz: fitting target (+-3 %)
    admittance: two_sided        # modal damping: Table 3.4 Q_m 514 (shaft press-fit; insensitive to the hub
                                 # boundary condition, 3.2.1)
    source: "Table 5.4; rotation Table 3.5"

rotor:
  # "the Shinsei rotor was loosely scaled up" (3.1.5): outer lip, thin flange, thick inner hub (3.1.3);
  # identical to the one-sided rotors "except for a slightly larger inner diameter and a minor ridge on the
  # inner hub" (3.1.4): lip and flange (thickness from the lip-dominance criterion over both arrays, width from
  # the one-sided rows) are those of one_sided.yaml. The hub is a judgement; the two-sided f_R-R(0.170) row
  # (+1.5 % above the one-sided one in Table 5.4) is a residual check: a hub change cannot move a lip-dominated
  # mode by that much in this model.
  temp_coeff_per_k: -3.0e-4
  lip_segment: lip
  polymer:
    thickness_m: 1.778e-4        # 7 mil (3.1.6)
    r_in_m: 0.0358903            # trimmed to the lip (3.1.6)
    r_out_m: 0.0378
  segments:
    - name: hub                  # larger bore for brush access (judgement 8 mm radius; the thesis gives none)
      r_in_m: 0.0080
      r_out_m: 0.0115
      layers:
        - {material: aluminium_6061, z_bottom_m: -0.00085, z_top_m: 0.0050}
    - name: inner_flange
      r_in_m: 0.0115
      r_out_m: 0.0215
      layers:
        - {material: aluminium_6061, z_bottom_m: -0.00085, z_top_m: 0.00085}
    - name: ridge
      r_in_m: 0.0215
      r_out_m: 0.0240
      layers:
        - {material: aluminium_6061, z_bottom_m: -0.00085, z_top_m: 0.0025}
    - name: outer_flange         # 1.7 mm: thinnest lip-dominated flange (see above)
      r_in_m: 0.0240
      r_out_m: 0.0358903
      layers:
        - {material: aluminium_6061, z_bottom_m: -0.00085, z_top_m: 0.00085}
    - name: lip
      r_in_m: 0.0358903          # lip radial width 1.910 mm: least squares on the one-sided Table 5.4 f_R-R
      r_out_m: 0.0378            # 0.3 mm inside the stator rim (judgement)
      material: aluminium_6061
      z_bottom_m: -0.00155       # lower lip 0.7 mm below the flange underside (judgement, ~1.27 x USR60's)

rotors:
  # f_ideal: Table 5.4 / Table 3.3 FEM x 0.997 (5.3.2)
  "0.170":
    lip_height_in: 0.170
    polymer_material: ekonol_ptfe_20pct
    friction_coefficient: 0.14
    f_fem_hz: 44115.0
    f_rr_thesis_hz: 50255.0      # Table 5.4: fitting target
    f_ideal_hz: 43983.0
    delta_f_hz: 0.0
    source: "Table 5.4"
  "0.180":
    lip_height_in: 0.180
    polymer_material: ekonol_ptfe_20pct
    friction_coefficient: 0.14
    f_fem_hz: 46057.0
    f_ideal_hz: 45918.8
    delta_f_hz: 0.0
    source: "Table 3.3 x 0.997"
  "0.190":
    lip_height_in: 0.190
    polymer_material: ekonol_ptfe_20pct
    friction_coefficient: 0.14
    f_fem_hz: null               # NOT in the thesis (Table 3.3 stops at 0.180 in)
    f_ideal_hz: 47855.0          # EXTRAPOLATED: linear in lip height through Table 3.3's 0.170/0.180 values
                                 # (46.057 + 1.942 = 47.999 kHz) x 0.997; flagged, lower confidence
    delta_f_hz: 0.0
    notes: "f_ideal extrapolated (no FEM value in the thesis)"
    source: "extrapolation of Table 3.3 x 0.997"
default_rotor: "0.170"

contact:
  preload_n: 258.0               # 58 lb (3.1.3)
  r_in_m: 0.0358903              # overlap of tooth tips and polymer ring (= the lip)
  r_out_m: 0.0378
  polymer_temperature_offset_k: 10.0

drive:
  band_hz: [29000.0, 34000.0]    # judgement: just below resonance to ~15 % above

thermal:
  # Lumped network of physics/thermal.py; estimates from the construction of 3.1.4 (see usr60.yaml for the
  # method): the stator spins on the shaft, so its path to the housing runs through shaft and bearings, and
  # the housing is polycarbonate. The rotor node lumps both rotors. Not fitted to Table 4.1.
  c_stator: 72.0            # [J/K] as the one-sided stator
  c_rotor: 50.0             # [J/K] two Al rotors 2 x 23 g x 896 + Belleville springs
  c_housing: 140.0          # [J/K] polycarbonate housing ~115 g x 1200
  g_stator_housing: 0.15    # [W/K] shaft, brushes and two small bearings (judgement)
  g_rotor_housing: 0.30     # [W/K] both rotors through rubber shims and springs to the caps
  g_stator_rotor: 0.50      # [W/K] polymer in contact on both faces
  g_housing_ambient: 0.28   # [W/K] h ~12 W/(m^2 K) over ~0.023 m^2
  g_stator_air: 0.70        # [W/K] single air path across both stator faces and through the teeth (Figure 3.40b)
  g_rotor_air: 0.30         # [W/K]

calibration:
  # The calibrated track (the default for emulation): the prototype family's one geometric scalar, set from
  # one Table 4.1 row's no-load speed; the piezo inner radius and plate thickness re-fitted to Table 3.4 C and
  # Table 5.4 f_R-R with it, k_eff then a check (`python -m twm_model.reports.calibration` re-derives this;
  # the same block in one_sided.yaml and two_sided.yaml: one stator design, 3.1.4).
  dimension: tooth_height
  value_m: 0.0038746
  refit: {piezo_inner_radius: 0.0265283, plate_thickness: 0.0039055}
  row: "one_sided 0.170 in, 150 V_p, 31.2 kHz: no-load speed 93 rpm (Table 4.1)"
