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
    frequency.nominal_resonance_hz: 39081.1  # model: scripts/calibrate_driver.py, 22 degC
    tracking.calibration_speed_rad_s: [0, 0.246, 0.309, 0.387, 0.487, 0.615, 0.78, 0.994, 1.275, 1.652, 2.167, 2.856, 3.806, 5.107, 6.897, 9.296, 12.404, 16.205, 20.593, 25.078, 27.988, 29.563, 30.577, 31.146, 31.289]
    tracking.calibration_sensor_v: [0, 5.658, 6.167, 6.746, 7.41, 8.174, 9.061, 10.098, 11.315, 12.75, 14.453, 16.509, 19.011, 22.106, 26.013, 30.89, 36.954, 44.414, 53.233, 62.252, 68.439, 72.139, 74.622, 76.068, 76.472]
    tracking.calibration_phase_shift_rad: [0, 0, 0, 0, 0, 0, 0, 0, -0.001, -0.003, -0.005, -0.009, -0.016, -0.029, -0.048, -0.077, -0.12, -0.179, -0.253, -0.325, -0.358, -0.366, -0.368, -0.368, -0.368]
    tracking.rated_speed_rad_s: 16.29  # model: scripts/calibrate_driver.py, 22 degC
  "0.125": {}
  "0.135": {}

frequency:
  band_hz: [38500.0, 45000.0]      # the motor preset's drive band
  start_hz: 44000.0                # judgement: well above resonance, inside the band
  sweep_rate_hz_per_s: 2000.0      # judgement: 44 -> 40.8 kHz in ~2 s
  slew_hz_per_s: 4000.0            # judgement: the VCO's rate limit for the tracking loops
  temp_coeff_per_k: -4.0e-4        # thesis 5.3.2: stator -0.4 % per 10 K (compensation of floor/estimate)
  reference_temperature_c: 30.0    # thesis: the motors were characterised at 30 degC
  nominal_resonance_hz: 39079.3  # model: scripts/calibrate_driver.py, 22 degC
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
  calibration_speed_rad_s: [0, 0.236, 0.294, 0.367, 0.459, 0.575, 0.724, 0.916, 1.164, 1.491, 1.927, 2.508, 3.282, 4.336, 5.751, 7.609, 10.029, 12.93, 16.205, 19.677, 23.219, 25.744, 27.236, 27.963, 28.142]
  calibration_sensor_v: [0, 5.567, 6.052, 6.602, 7.227, 7.943, 8.765, 9.712, 10.821, 12.114, 13.62, 15.403, 17.55, 20.144, 23.354, 27.246, 31.971, 37.654, 44.15, 51.143, 58.391, 63.478, 66.639, 68.318, 68.767]
  calibration_phase_shift_rad: [0, 0, 0, 0, 0, 0, 0, 0, 0, -0.001, -0.003, -0.005, -0.012, -0.021, -0.037, -0.061, -0.094, -0.141, -0.2, -0.265, -0.334, -0.374, -0.392, -0.4, -0.402]
  rated_speed_rad_s: 16.755  # model: scripts/calibrate_driver.py, 22 degC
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
