# Shinsei USR60 (thesis 3.1.1): authentic stator (NEPEC N-61 ceramic) and the USR60 rotor array.
# Units: SI, the unit is in every key (_m, _hz, _n, _k, _per_k); lip heights in inches as in the thesis.
# z = 0 is the Kirchhoff reference plane of each body; z points from the stator toward the rotor.
# Every estimated dimension says which thesis constraint it satisfies; `python -m
# twm_model.reports.fit_geometry` prints each constraint and the value this file achieves.
schema: twm-motor-preset/1
name: usr60
description: >-
  Shinsei USR60, 60 mm phosphor-bronze stator with 72 trapezoidal teeth and one 0.5 mm NEPEC N-61 ring,
  aluminium rotors with 7 mil Ekonol/PTFE; nine-wavelength B0,9 traveling wave.
n_waves: 9                       # B0,9 (3.1.1)
two_sided: false
reference_temperature_k: 303.15  # motor held at 30 C (Tables 5.1, 5.4)
rayleigh_ritz:
  n_out_of_plane: 30             # 5.1.1
  n_in_plane: 10                 # 5.1.1

stator:
  # The USR60 stator has "identical geometry and dimensions" to the mock Shinsei (3.1.2): every dimension
  # below is shared with mock_shinsei.yaml and was fitted there (PZT-4: Table 5.4 f_R-R, Table 3.4 C, k_eff);
  # this stator's own Table 3.4 C and k_eff are checks (N-61 constants are supplier ratios, 3.3.1). As there,
  # the sections are the a-priori track and the `calibration` block at the end the calibrated one.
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
        - {material: nepec_n61, z_bottom_m: -0.0016815, z_top_m: -0.0011815, piezo_ring: main}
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
    # bonded face down in the authentic USR60 (3.1.6); sign conventions only (orientation is automatic)
    - {name: main, poling: -1, electrode_face: bottom}
  electrodes:
    layout: shinsei              # two arrays of 8 half-wave sectors, quarter-wave sensor between (3.1.1)
    ring: main
    sectors_per_array: 8
    etch_line_width_m: 0.0010    # "approximately 1mm wide" (3.1.6)
  modal:
    # (5.10) update, 30 C: mean of the Table 3.5 (vibrometer, 20 C) pair 39.278/39.273 kHz, scaled -0.4 %
    # for 30 C; the same rule reproduces every stator row of Table 5.4. Delta f = 5 Hz x 0.996.
    f_ideal_hz: 39118.4
    delta_f_hz: 5.0
    mode_rotation_wavelengths: 0.03125   # lambda/32 (Table 3.5)
    temp_coeff_per_k: -4.0e-4            # -0.4 % per 10 K for the metal stator (5.3.2)
    f_rr_thesis_hz: null                 # the thesis gives no R-R value for the authentic USR60
    admittance: usr60                    # modal damping: Table 3.4 Q_m 1408/1205 (red/white), stator bolted
                                         # to the housing as in the motor (its traces "no different when the hub
                                         # is free", 3.2.1)
    source: "Table 3.5 mean x 0.996 (5.3.2); delta f Table 3.5; rotation Table 3.5"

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
  # f_ideal = FEM (Table 3.2) x (1 - 0.003) for 30 C (5.3.2), delta f = 0 (isotropic aluminium, 5.1.1)
  nom:
    lip_height_in: 0.115         # the authentic rotor: 0.115 in lip, 30 % Ekonol blend (3.1.5, 3.3.3)
    polymer_material: ekonol_ptfe_30pct
    friction_coefficient: 0.152  # measured in situ (3.3.3)
    f_fem_hz: 50051.0
    f_ideal_hz: 49900.8
    delta_f_hz: 0.0
    lowest_stable_hz: 40600.0    # stable only down to 40.6 kHz at 150 Vp (4.1): driver protection input
    source: "Table 3.2 (0.115 in) x 0.997"
  "0.095":
    lip_height_in: 0.095
    polymer_material: ekonol_ptfe_20pct
    friction_coefficient: 0.14   # Table 5.3
    f_fem_hz: 43408.0
    f_ideal_hz: 43277.8
    delta_f_hz: 0.0
    notes: "nearly impossible to drive (4.1)"
    source: "Table 3.2 x 0.997"
  "0.105":
    lip_height_in: 0.105
    polymer_material: ekonol_ptfe_20pct
    friction_coefficient: 0.14
    f_fem_hz: 46768.0
    f_ideal_hz: 46627.7
    delta_f_hz: 0.0
    lowest_stable_hz: 40100.0    # "would not run below 40.1kHz" (4.1)
    source: "Table 3.2 x 0.997"
  "0.115":
    lip_height_in: 0.115
    polymer_material: ekonol_ptfe_20pct
    friction_coefficient: 0.14
    f_fem_hz: 50051.0
    f_ideal_hz: 49900.8
    delta_f_hz: 0.0
    lowest_stable_hz: 40500.0    # "could be driven stably at 40.5kHz" (4.1)
    source: "Table 3.2 x 0.997"
  "0.125":
    lip_height_in: 0.125
    polymer_material: ekonol_ptfe_20pct
    friction_coefficient: 0.14
    f_fem_hz: 53049.0
    f_rr_thesis_hz: 59402.0      # Table 5.4 (same rotor as the mock Shinsei's)
    f_ideal_hz: 52890.0          # Table 5.4 (= 53.049 x 0.997)
    delta_f_hz: 0.0
    source: "Table 3.2 x 0.997 = Table 5.4"
  "0.135":
    lip_height_in: 0.135
    polymer_material: ekonol_ptfe_20pct
    friction_coefficient: 0.14
    f_fem_hz: 55568.0
    f_ideal_hz: 55401.3
    delta_f_hz: 0.0
    source: "Table 3.2 x 0.997"
default_rotor: nom

contact:
  preload_n: 160.0               # 36 lb (3.1.3, 4.0)
  r_in_m: 0.0281811              # overlap of tooth tips and polymer ring (= the lip)
  r_out_m: 0.0298
  polymer_temperature_offset_k: 10.0   # polymer assumed 10 K above the motor (40 C at 30 C, 5.2)

drive:
  # allowed drive band [Hz] for the driver (judgement: from just below the 30 C stator resonance to
  # ~15 % above it, the operating side of a TWM); the rotor's lowest_stable_hz is a protection input.
  band_hz: [38500.0, 45000.0]

thermal:
  # Lumped network of physics/thermal.py (stator, rotor, housing nodes). Capacities are mass x specific heat;
  # conductances are estimates from the construction of 3.1.1 and the heat paths of 3.4.2, checked against the
  # Figure 3.41 narrative (uncooled: nearly linear rise, no levelling after 5 min, 50-65 C after extended
  # running, housing up to 65 C; forced air: levels near 30 C within 4-5 min). Not fitted to Table 4.1.
  c_stator: 33.0            # [J/K] phosphor bronze body 82 g (model) x 380 J/(kg K) + PZT ring ~5 g x 420
  c_rotor: 20.0             # [J/K] Al rotor 12 g x 896 + steel shaft/Belleville spring ~20 g x 460
  c_housing: 112.0          # [J/K] cast Al housing: 240 g motor - stator - rotor - shaft/bearings = ~125 g x 900
  g_stator_housing: 0.40    # [W/K] conduction through the 0.8 mm flange (2 pi k t / ln(r2/r1) = 0.57 W/K,
                            # k = 70 W/(m K)) in series with the bolted hub contact (~1.3 W/K)
  g_rotor_housing: 0.10     # [W/K] Belleville spring, shaft flange and ball bearing (poor path, judgement)
  g_stator_rotor: 0.20      # [W/K] through the polymer in contact: k ~0.3 W/(m K), ~1e-4 m^2 in contact / 0.18 mm
  g_housing_ambient: 0.23   # [W/K] natural convection + radiation, h ~12 W/(m^2 K) over ~0.015 m^2, plus the mount
  g_stator_air: 0.40        # [W/K] forced air over the stator faces and teeth, h ~65 W/(m^2 K) over ~0.006 m^2
  g_rotor_air: 0.20         # [W/K] forced air impinging on the rotor (3.4.2: the jet hits the rotor first)

calibration:
  # The calibrated track (the default for emulation): the Shinsei family's one geometric scalar, set from one
  # Table 4.1 row's no-load speed; the piezo inner radius and ring thickness re-fitted to Table 3.4 C and
  # Table 5.4 f_R-R with it, k_eff then a check (`python -m twm_model.reports.calibration` re-derives this;
  # the same block in mock_shinsei.yaml and usr60.yaml: one stator geometry, 3.1.2).
  dimension: tooth_height
  value_m: 0.0027469
  refit: {piezo_inner_radius: 0.0184883, ring_thickness: 0.0029141}
  row: "mock_shinsei 0.125 in, 150 V_p, 41.9 kHz: no-load speed 122 rpm (Table 4.1)"
