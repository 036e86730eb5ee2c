# Mock Shinsei (thesis 3.1.2): in-house copy of the USR60 stator, "identical in every dimensional detail",
# with PZT-4 rings on alloy 544 phosphor bronze, run in the Shinsei housing with the 0.125 in rotor.
# Units: SI, the unit is in every key (_m, _hz, _n, _k, _per_k); lip heights in inches as in the thesis.
# z = 0 is the Kirchhoff reference plane of each body; z points from the stator toward the rotor.
# Every estimated dimension says which thesis constraint it satisfies; `python -m
# twm_model.reports.fit_geometry` prints each constraint and the value this file achieves.
schema: twm-motor-preset/1
name: mock_shinsei
description: >-
  Mock Shinsei: the USR60 stator geometry with a 0.5 mm PZT-4 ring (mode splitting 178 Hz, rotation
  3 lambda/32), in the USR60 housing with the 0.125 in aluminium rotor and 7 mil 20 % Ekonol/PTFE.
n_waves: 9                       # B0,9 (3.1.1)
two_sided: false
reference_temperature_k: 303.15  # motor held at 30 C (Tables 5.1, 5.4)
rayleigh_ritz:
  n_out_of_plane: 30             # 5.1.1
  n_in_plane: 10                 # 5.1.1

stator:
  # Geometry identical to usr60.yaml (3.1.2). The sections below are the a-priori track: the estimated
  # dimensions are fitted HERE, where the thesis gives constraints for this stator in the characterised
  # ceramic (PZT-4): f_R-R of Table 5.4, capacitance and k_eff of Table 3.4 (the clamped row, as the motor
  # clamps the hub). The `calibration` block at the end gives the calibrated track (structure/dimensions.py
  # names every dimension the thesis does not give).
  rr_inner_m: 0.0100             # clamp radius = flange inner radius at the hub (judgement: hub radius ~1/3 of b)
  segments:
    - name: hub                  # thick centre hub bolted to the housing (3.1.1); rigid, mass/plot only
      r_in_m: 0.0040             # bore for the 8 mm shaft region (judgement)
      r_out_m: 0.0100
      layers:
        - {material: phosphor_bronze_544, z_bottom_m: -0.0030, z_top_m: 0.0030}
    - name: flange               # thin flange: supports the ring, "does not significantly contribute to" its
      r_in_m: 0.0100             # bending (3.1.1): f_R-R and k_eff change < 0.2 % for 0.5-1.6 mm
      r_out_m: 0.018583          # = ring inner radius (fitted, see ring)
      layers:                    # flush with the ring's flat underside, 0.8 mm thick (judgement)
        - {material: phosphor_bronze_544, z_bottom_m: -0.0011815, z_top_m: -0.0003815}
    - name: ring                 # thick outer ring; thickness 2.363 mm fitted to Table 5.4 f_R-R (mock stator)
      r_in_m: 0.018583           # = piezo inner radius, fitted to the mock's Table 3.4 capacitance
      r_out_m: 0.0300            # 60 mm diameter (3.1.1)
      layers:
        - {material: phosphor_bronze_544, z_bottom_m: -0.0011815, z_top_m: 0.0011815}
        # single 0.5 mm ring bonded "directly beneath the teeth", "extending to the edge" (3.1.1, 3.1.3); its
        # inner radius fitted to the Table 3.4 capacitance of the mock Shinsei (same geometry, PZT-4)
        - {material: pzt4, z_bottom_m: -0.0016815, z_top_m: -0.0011815, piezo_ring: main}
  teeth:
    - count: 72                  # 3.1.1
      material: phosphor_bronze_544
      z_base_m: 0.0011815
      z_tip_m: 0.0027255          # tooth height 1.544 mm: the tooth mass, fitted to the mock's Table 3.4 k_eff
                                 # (target corrected for the neglected tooth stiffness, see fit_geometry)
      r_base_in_m: 0.018583      # trapezoidal radial section (3.1.1): base spans the ring over the piezo ...
      r_base_out_m: 0.0300
      r_tip_in_m: 0.0270         # ... tip narrower, 3 mm (judgement; wider than the 1.62 mm rotor lip it carries)
      r_tip_out_m: 0.0300
      slit_width_m: 0.0006       # slits between the 72 teeth (judgement: ~25 % of the 2.6 mm pitch)
  piezo_rings:
    # bonded with the segmented electrode facing out (3.1.6); sign conventions only
    - {name: main, poling: -1, electrode_face: bottom}
  electrodes:
    layout: shinsei              # two arrays of 8 half-wave sectors, quarter-wave sensor between (3.1.1)
    ring: main
    sectors_per_array: 8
    etch_line_width_m: 0.0010    # "approximately 1mm wide" (3.1.6)
  modal:
    f_ideal_hz: 39960.0                  # Table 5.4 (40.031/40.210 kHz at 20 C, -0.4 %)
    delta_f_hz: 178.0                    # Table 5.4
    mode_rotation_wavelengths: 0.09375   # 3 lambda/32 (Table 3.5)
    temp_coeff_per_k: -4.0e-4            # -0.4 % per 10 K (5.3.2)
    f_rr_thesis_hz: 38975.0              # Table 5.4 Rayleigh-Ritz: the fitting target (+-3 %)
    admittance: mock_shinsei_clamped     # modal damping: Table 3.4 Q_m 418, hub clamped as in the motor (free:
                                         # 920; "clamping of the hub introduces considerable damping", 3.2.1)
    source: "Table 5.4"

rotor:
  # USR60 rotor (3.1.1, 3.1.5): aluminium; thick outer lip (narrower than tall), thin flange, intermediate
  # ridge where the Belleville preload acts, thick hub. Only the upper lip height changes across the
  # array; the lower lip (below the flange) is held constant (3.1.5). z = 0: flange mid-plane.
  # The B0,9 mode is lip-dominated ("predominantly influenced by the geometry of the thick outer ring ... lip",
  # 3.1.5): the flange is the thinnest (0.1 mm steps) for which the deflection of every rotor of the array
  # rises all the way to the lip instead of peaking inside the flange (1.1 mm: the 0.135 in rotor's flange
  # bulges 4 % above the lip; 1.0 mm: 14 %).
  temp_coeff_per_k: -3.0e-4      # -0.3 % per 10 K (5.3.2)
  lip_segment: lip
  polymer:
    thickness_m: 1.778e-4        # lapped to 7 mil "to match ... the nominal Shinsei USR60 rotor" (3.1.6)
    r_in_m: 0.0281811            # trimmed to the lip (3.1.6)
    r_out_m: 0.0298
  segments:
    - name: hub
      r_in_m: 0.0040
      r_out_m: 0.0090
      layers:
        - {material: aluminium_6061, z_bottom_m: -0.0006, z_top_m: 0.0040}
    - name: inner_flange
      r_in_m: 0.0090
      r_out_m: 0.0170
      layers:
        - {material: aluminium_6061, z_bottom_m: -0.0006, z_top_m: 0.0006}
    - name: ridge                # preload ridge (3.1.1), "near the node" (3.1.5): W 6-12 % of the lip's
      r_in_m: 0.0170
      r_out_m: 0.0190
      layers:
        - {material: aluminium_6061, z_bottom_m: -0.0006, z_top_m: 0.0020}
    - name: outer_flange         # 1.2 mm: thinnest lip-dominated flange (see above)
      r_in_m: 0.0190
      r_out_m: 0.0281811
      layers:
        - {material: aluminium_6061, z_bottom_m: -0.0006, z_top_m: 0.0006}
    - name: lip                  # z_top = z_bottom + lip height of each rotor
      r_in_m: 0.0281811          # lip radial width 1.619 mm fitted to Table 5.4 f_R-R(0.125) = 59.402 kHz
      r_out_m: 0.0298            # 0.2 mm inside the stator rim (judgement)
      material: aluminium_6061
      z_bottom_m: -0.0011        # lower lip 0.5 mm below the flange underside (judgement; fixed across the array,
                                 # 3.1.5)

rotors:
  # the USR60 array's 0.125 in rotor (4.2); same rotor geometry as usr60.yaml
  "0.125":
    lip_height_in: 0.125
    polymer_material: ekonol_ptfe_20pct
    friction_coefficient: 0.14
    f_fem_hz: 53049.0
    f_rr_thesis_hz: 59402.0      # Table 5.4
    f_ideal_hz: 52890.0          # Table 5.4 (= 53.049 x 0.997)
    delta_f_hz: 0.0
    source: "Table 3.2 x 0.997 = Table 5.4"
default_rotor: "0.125"

contact:
  preload_n: 160.0               # 36 lb (3.1.3, 4.0)
  r_in_m: 0.0281811              # overlap of tooth tips and polymer ring (= the lip)
  r_out_m: 0.0298
  polymer_temperature_offset_k: 10.0   # polymer assumed 10 K above the motor (40 C at 30 C, 5.2)

drive:
  # allowed drive band [Hz] for the driver (judgement: from just below the 30 C stator resonance to
  # ~15 % above it, the operating side of a TWM); the rotor's lowest_stable_hz is a protection input.
  band_hz: [39300.0, 46000.0]

thermal:
  # Same construction and housing as the USR60 (3.1.2: identical stator geometry, authentic Shinsei housing);
  # see usr60.yaml for the derivation of each constant. Not fitted to Table 4.1.
  c_stator: 33.0            # [J/K]
  c_rotor: 20.0             # [J/K]
  c_housing: 112.0          # [J/K]
  g_stator_housing: 0.40    # [W/K]
  g_rotor_housing: 0.10     # [W/K]
  g_stator_rotor: 0.20      # [W/K]
  g_housing_ambient: 0.23   # [W/K]
  g_stator_air: 0.40        # [W/K]
  g_rotor_air: 0.20         # [W/K]

calibration:
  # The calibrated track (the default for emulation): the Shinsei family's one geometric scalar, set from one
  # Table 4.1 row's no-load speed; the piezo inner radius and ring thickness re-fitted to Table 3.4 C and
  # Table 5.4 f_R-R with it, k_eff then a check (`python -m twm_model.reports.calibration` re-derives this;
  # the same block in mock_shinsei.yaml and usr60.yaml: one stator geometry, 3.1.2).
  dimension: tooth_height
  value_m: 0.0027469
  refit: {piezo_inner_radius: 0.0184883, ring_thickness: 0.0029141}
  row: "mock_shinsei 0.125 in, 150 V_p, 41.9 kHz: no-load speed 122 rpm (Table 4.1)"
