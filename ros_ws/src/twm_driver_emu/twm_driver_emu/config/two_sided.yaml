# Driver configuration for the two-sided prototype (thesis 3.1.4): the symmetric stator between two rotors, all
# 18 sectors of each ring driven, so NO sensor electrode: the driver can only run open-loop fixed frequency
# (as the thesis's laboratory rack did) or close a speed loop on the encoder. 175 Vp (thesis 4.4: "all
# subsequent tests were carried out at 175Vp"). Units are in every key. "model": measured on the twm_model
# motor model (ideal-wave steady state, no load, 150 Vp, 30 degC); "judgement": an engineering choice.
schema: twm-driver-config/1
preset: two_sided
description: >-
  Open-loop driver for the two-sided prototype (no sensor electrode): 24 V supply, 175 V peak, fixed
  frequency after a sweep down from 33.8 kHz.
sensor_electrode: false

# The thesis gives no lowest stable frequency: the floor is the resonance estimate plus the margin.
default_rotor: "0.170"
rotors:
  "0.170": {}
  "0.180": {}
  "0.190": {}

frequency:
  band_hz: [29000.0, 34000.0]      # the motor preset's drive band
  start_hz: 33800.0                # judgement: well above resonance, inside the band
  sweep_rate_hz_per_s: 1000.0      # judgement: open loop, no pull-out detection: slower
  slew_hz_per_s: 4000.0            # judgement: the VCO's rate limit for the tracking loops
  temp_coeff_per_k: -5.0e-4        # the motor preset's placeholder (3.2.1: "more temperature dependent")
  reference_temperature_c: 30.0    # thesis: the motors were characterised at 30 degC
  nominal_resonance_hz: 30800.0    # model: no steady state below ~30.8 kHz at 150 Vp, 30 degC
  floor_margin_hz: 600.0           # judgement: no sensor, so no pull-out detection: wide margin
  default_fixed_hz: 32000.0        # thesis 4.4: "driven optimally at 32.0kHz"

output:
  rated_voltage_rms: 100.0         # thesis 4.1: factory specification 100 V rms (141 V peak)
  voltage_peak: 175.0              # thesis 4.4
  voltage_limit_peak: 200.0        # thesis 4.4 went to 200 Vp
  min_voltage_peak: 150.0          # thesis 4.4: 150 Vp "rejected as a valid operating voltage" for this motor
  amplitude_slew_v_per_s: 1500.0
  phase_slew_rad_per_s: 30.0
  min_phase_rad: 0.15
  current_limit_a: 2.5             # judgement: the bimorph draws ~0.9 A at 150 Vp
  current_trip_a: 4.0
  output_resistance_ohm: 3.0

supply:
  voltage_v: 24.0
  internal_resistance_ohm: 0.3
  current_limit_a: 5.0
  efficiency: 0.85
  quiescent_power_w: 2.0
  boost_gain: 8.6                  # 24 V bus -> 206 V peak at full modulation
  undervoltage_warn_fraction: 0.9
  undervoltage_trip_fraction: 0.5
  undervoltage_release_fraction: 0.6

tracking:
  # no sensor: the amplitude calibration is unused (kept for the schema)
  calibration_speed_rad_s: [0.0, 5.0, 10.0, 15.0, 20.0]
  calibration_sensor_v: [0.0, 1.0, 2.0, 3.0, 4.0]
  # not calibrated for phase lock yet (run scripts/calibrate_driver.py): a flat table holds the start
  # frequency's phase
  calibration_phase_shift_rad: [0.0, 0.0, 0.0, 0.0, 0.0]
  rated_speed_rad_s: 20.0          # judgement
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
