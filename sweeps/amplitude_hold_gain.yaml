# The amplitude-hold tracking gain of the Shinsei-style driver (tracking.amplitude_gain_hz_per_s: how fast
# the drive frequency moves to hold the sensor-electrode amplitude at its target) against the load and the
# ambient temperature: the USR60 starts at 8 rad/s (open-loop speed input), takes its load at 3 s, and the
# response to a speed step to 14 rad/s at 5 s is measured from 5 to 10 s.
# `twm sweep sweeps/amplitude_hold_gain.yaml` (60 runs of 10 s).
schema: twm-sweep/1
name: amplitude_hold_gain
description: amplitude-hold tracking gain against load and ambient (USR60, Shinsei-style driver)
scenario:
  schema: twm-scenario/1
  name: amplitude_hold_load_step
  description: USR60, amplitude hold, open-loop speed input at 8 rad/s, a load at 3 s, a speed step to 14 rad/s at 5 s
  duration: 10.0
  model: {preset: usr60, ambient_temperature: 22.0}
  driver: {preset: usr60}
  steps:
    - {enable: true, speed: 8.0, tracking: amplitude_hold, speed_mode: open_loop}
    - {at: 3.0, load: {constant_torque: 0.05}}
    - {at: 5.0, speed: 14.0}
grid:
  driver.tracking.amplitude_gain_hz_per_s: [300, 1000, 3000, 10000, 30000]
  steps[1].load.constant_torque: [0.0, 0.05, 0.1, 0.15]
  ambient: [15.0, 25.0, 35.0]
metrics:
  window: [5.0, 10.0]
  band: 0.02
  steady: 1.0
plot:
  metrics: [settling_time_s, overshoot_pct, speed_error_rad_s]
  x: driver.tracking.amplitude_gain_hz_per_s
  y: steps[1].load.constant_torque
  facet: ambient
