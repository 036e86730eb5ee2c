# Driver configuration for the mock Shinsei (thesis 3.1.2): the USR60 stator geometry with a PZT-4 ring, in the
# USR60 housing with the 0.125 in rotor. Same electronics as usr60.yaml; frequencies and calibration differ.
# Units are in every key. "model": measured on the twm_model motor model (ideal-wave steady state, no load,
# 150 Vp, 30 degC; see the package README, "Calibration"); "judgement": an engineering choice.
schema: twm-driver-config/1
preset: mock_shinsei
description: >-
  Shinsei-style driver for the mock Shinsei: 24 V supply, 150 V peak, start-up sweep from 45 kHz.
sensor_electrode: true

# The thesis gives no lowest stable frequency for this assembly (4.2: "impacted sooner by the contact
# instability" than the USR60): the floor is the resonance estimate plus the margin.
default_rotor: "0.125"
rotors:
  "0.125": {}

frequency:
  band_hz: [39300.0, 46000.0]      # the motor preset's drive band
  start_hz: 45000.0                # judgement: well above resonance, inside the band
  sweep_rate_hz_per_s: 2000.0      # judgement: 44 -> 40.8 kHz in ~2 s
  slew_hz_per_s: 4000.0            # judgement: the VCO's rate limit for the tracking loops
  temp_coeff_per_k: -4.0e-4        # thesis 5.3.2: stator -0.4 % per 10 K (compensation of floor/estimate)
  reference_temperature_c: 30.0    # thesis: the motors were characterised at 30 degC
  nominal_resonance_hz: 40100.0    # model: pull-out frequency at 150 Vp, 30 degC, no load
  floor_margin_hz: 400.0           # judgement: no squeal limit known, keep clear
  default_fixed_hz: 41900.0        # thesis 4.2: 41.9 kHz, the rated operating frequency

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
  # model: no-load speed against sensor amplitude at 150 Vp, 30 degC, frequencies 45 -> 41.4 kHz
  calibration_speed_rad_s: [0.0, 0.74, 2.12, 5.67, 10.46, 16.93, 21.48, 24.5, 27.46]
  calibration_sensor_v: [0.0, 9.09, 14.61, 24.93, 37.03, 54.21, 70.15, 81.2, 92.23]
  # not calibrated for phase lock yet (run scripts/calibrate_driver.py): a flat table holds the start
  # frequency's phase
  calibration_phase_shift_rad: [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
  rated_speed_rad_s: 21.48         # model: at 41.8 kHz, 150 Vp, 30 degC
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
  phase_loss_ratio: 0.3
  phase_loss_time_s: 0.05
  min_check_voltage_fraction: 0.3
  reversal_speed_rad_s: 0.5
  reversal_max_wait_s: 0.3
