# Speed steps and load steps on the USR60 with the Shinsei-style driver: the speed response to the
# setpoint (open loop through the sensor amplitude), a reversal, and the speed droop under load steps.
schema: twm-scenario/1
name: speed_load_step
description: USR60 speed steps, a reversal and load steps (Shinsei-style driver, amplitude hold)
duration: 30.0
model:
  preset: usr60
  ambient_temperature: 30.0
  cooling: forced_air
  cooling_air_temperature: 30.0
driver:
  preset: usr60
steps:
  - {enable: true, direction: 1, speed: 10.0, tracking: amplitude_hold, speed_mode: open_loop}
  - {at: 5.0, speed: 20.0}
  - {at: 9.0, load: {constant_torque: 0.2}}
  - {at: 13.0, load: {constant_torque: 0.4}}
  - {at: 17.0, load: {constant_torque: 0.0}}
  - {at: 20.0, speed: 5.0}
  - {at: 23.0, note: "reverse", speed: -10.0}
  - {at: 28.0, enable: false}
