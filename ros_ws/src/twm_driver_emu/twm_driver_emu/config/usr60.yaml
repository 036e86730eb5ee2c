# Driver configuration for the Shinsei USR60 (thesis 3.1.1) with its driver (3.4.2, Figure 3.41).
# Units are in every key. Every value is a setting or a calibration of the drive electronics, not physics.
# "model": measured on the twm_model motor model at nominal conditions (see the README of this package,
# "Calibration"); "thesis": from T. S. Glenn's thesis; "judgement": an engineering choice.
schema: twm-driver-config/1
preset: usr60
description: >-
  Shinsei-style driver for the USR60: 24 V supply, two-phase output at 150 V peak (100 V rms rated, measured
  5-10 % higher, 4.1), start-up sweep from 44 kHz, sensor-electrode amplitude hold.
sensor_electrode: true

# Rotor-specific settings: the lowest stable frequency at 150 Vp and 30 degC (contact instability, "squeal",
# thesis 4.1; the same values as the motor preset's lowest_stable_hz) and calibration overrides (model:
# scripts/calibrate_driver.py --preset usr60 --rotor <rotor> writes them).
default_rotor: nom
rotors:
  nom: {lowest_stable_hz: 40600.0}       # "could only be driven down as far as 40.6kHz" (4.1)
  "0.095": {}                            # "nearly impossible to drive" (4.1): no floor known
  "0.105": {lowest_stable_hz: 40100.0}   # "would not run below 40.1kHz" (4.1)
  "0.115":                               # "could be driven stably at 40.5kHz" (4.1); Figure 3.41's rotor
    lowest_stable_hz: 40500.0
    frequency.nominal_resonance_hz: 39091.2  # model: scripts/calibrate_driver.py, 22 degC
    tracking.calibration_speed_rad_s: [0, 0.546, 0.702, 0.905, 1.18, 1.557, 2.075, 2.803, 3.842, 5.342, 7.527, 10.619, 14.922, 20.566, 24.343, 26.498, 28.333, 30.066, 31.457, 32.558, 33.681, 34.659, 35.401, 35.843, 35.943]
    tracking.calibration_sensor_v: [0, 8.688, 9.627, 10.732, 12.04, 13.605, 15.512, 17.868, 20.854, 24.754, 29.976, 37.084, 46.995, 60.481, 70.305, 77.409, 83.671, 89.779, 95.347, 100.213, 104.691, 108.471, 111.324, 113.063, 113.564]
    tracking.calibration_phase_shift_rad: [0, 0, 0, -0.002, -0.004, -0.005, -0.009, -0.014, -0.023, -0.039, -0.066, -0.109, -0.179, -0.281, -0.322, -0.322, -0.322, -0.322, -0.322, -0.322, -0.322, -0.322, -0.322, -0.322, -0.322]
    tracking.rated_speed_rad_s: 29.794  # model: scripts/calibrate_driver.py, 22 degC
  "0.125": {}
  "0.135": {}

frequency:
  band_hz: [38500.0, 45000.0]      # the motor preset's drive band
  start_hz: 44000.0                # judgement: well above resonance, inside the band
  sweep_rate_hz_per_s: 2000.0      # judgement: 44 -> 40.8 kHz in ~2 s
  slew_hz_per_s: 4000.0            # judgement: the VCO's rate limit for the tracking loops
  temp_coeff_per_k: -4.0e-4        # thesis 5.3.2: stator -0.4 % per 10 K (compensation of floor/estimate)
  reference_temperature_c: 30.0    # thesis: the motors were characterised at 30 degC
  nominal_resonance_hz: 39090.8  # model: scripts/calibrate_driver.py, 22 degC
  floor_margin_hz: 150.0           # judgement
  default_fixed_hz: 40800.0        # judgement: the rated operating frequency

output:
  rated_voltage_rms: 100.0         # thesis 4.1: factory specification 100 V rms (141 V peak)
  voltage_peak: 150.0              # thesis 4.1: the Shinsei driver measured 5-10 % higher: 150 V peak
  voltage_limit_peak: 160.0        # judgement: 13 % headroom above rated
  min_voltage_peak: 100.0          # thesis 4.1: below ~100 Vp operation is "not sustainable" (premature stall)
  amplitude_slew_v_per_s: 1500.0
  phase_slew_rad_per_s: 30.0
  min_phase_rad: 0.15
  current_limit_a: 1.5             # judgement: ~3x the capacitive current at 150 Vp, 44 kHz
  current_trip_a: 3.0
  output_resistance_ohm: 3.0

supply:
  voltage_v: 24.0
  internal_resistance_ohm: 0.3
  current_limit_a: 3.0
  efficiency: 0.85
  quiescent_power_w: 2.0
  boost_gain: 6.9                  # 24 V bus -> 165 V peak at full modulation
  undervoltage_warn_fraction: 0.9
  undervoltage_trip_fraction: 0.5
  undervoltage_release_fraction: 0.6

tracking:
  # model (scripts/calibrate_driver.py rewrites these): no-load speed against sensor amplitude and against the
  # sensor phase shift from its start-frequency value, at the working voltage on a cold motor, from the start
  # frequency down to the lowest stable one. The phase shift turns back near resonance: phase lock cannot go
  # faster than where its table turns flat.
  calibration_speed_rad_s: [0, 0.535, 0.684, 0.878, 1.137, 1.489, 1.968, 2.631, 3.569, 4.914, 6.834, 9.54, 13.172, 17.973, 22.987, 25.333, 27.017, 28.648, 30.09, 31.305, 32.176, 32.841, 33.371, 33.708, 33.785]
  calibration_sensor_v: [0, 8.619, 9.519, 10.572, 11.812, 13.282, 15.051, 17.22, 19.941, 23.46, 28.073, 34.229, 42.613, 53.988, 66.114, 73.325, 79.062, 84.611, 89.67, 94.223, 98.019, 101.034, 103.31, 104.718, 105.128]
  calibration_phase_shift_rad: [0, 0, 0, -0.001, -0.003, -0.004, -0.007, -0.012, -0.02, -0.035, -0.06, -0.1, -0.165, -0.259, -0.35, -0.363, -0.363, -0.363, -0.363, -0.363, -0.363, -0.363, -0.363, -0.363, -0.363]
  rated_speed_rad_s: 30.074  # model: scripts/calibrate_driver.py, 22 degC
  stop_below_rad_s: 0.05
  amplitude_gain_hz_per_s: 3000.0
  sweep_done_fraction: 1.0
  sensor_filter_s: 0.02
  noisy_filter_s: 0.2
  noisy_gain_factor: 0.3
  phase_gain_hz_per_s_per_rad: 3000.0

speed_loop:
  encoder_counts_per_rev: 16384
  speed_filter_s: 0.02
  kp_frequency_hz: 20.0
  ki_frequency_hz: 300.0
  kp_phase_rad: 0.02
  ki_phase_rad: 0.5
  kp_amplitude_v: 1.0
  ki_amplitude_v: 15.0

protection:
  pullout_gain_fraction: 0.5
  pullout_window_s: 0.5
  pullout_hysteresis_hz: 20.0
  max_pullouts: 5
  pullout_period_s: 60.0
  temperature_warn_c: 60.0
  temperature_limit_c: 75.0
  temperature_hysteresis_k: 5.0
  derate_min_fraction: 0.5
  stall_speed_rad_s: 0.3
  stall_time_s: 1.0
  stall_amplitude_fraction: 0.6
  sensor_open_ratio: 0.01
  sensor_open_time_s: 0.05
  sensor_open_noise_v: 0.02
  noise_warn_fraction: 0.03
  vibration_limit_ratio: 1.5
  vibration_limit_time_s: 0.03
  instability_current_fraction: 0.02
  instability_time_s: 0.2
  instability_margin_hz: 100.0
  phase_loss_ratio: 0.3
  phase_loss_time_s: 0.05
  min_check_voltage_fraction: 0.3
  reversal_speed_rad_s: 0.5
  reversal_max_wait_s: 0.3
