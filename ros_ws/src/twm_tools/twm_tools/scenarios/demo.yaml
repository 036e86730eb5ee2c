# The default scenario of `twm demo` / `make demo`: the USR60 with the Shinsei-style driver (amplitude hold,
# as the supplied driver), headless. Start-up sweep, two speed steps, a load step and back, then a warm-up
# segment of 36 s at the higher speed and load (the run ends with the motor running, so the last frame of
# the 3-D wave view shows the traveling wave). Short enough for `make demo` (under 5 minutes here, set-up included).
schema: twm-scenario/1
name: demo
description: USR60 + Shinsei-style driver - start-up, speed steps, a load step, warm-up
duration: 60.0
model:
  preset: usr60
  ambient_temperature: 22.0
  cooling: natural
driver:
  preset: usr60
steps:
  - {note: "enable, 8 rad/s (start-up sweep from 44 kHz)", enable: true, direction: 1, speed: 8.0, tracking: amplitude_hold, speed_mode: open_loop}
  - {at: 6.0, note: "speed step to 15 rad/s", speed: 15.0}
  - {at: 11.0, note: "speed step to 20 rad/s", speed: 20.0}
  - {at: 15.0, note: "load step: 0.3 N m", load: {constant_torque: 0.3}}
  - {at: 21.0, note: "load off", load: {constant_torque: 0.0}}
  - {at: 24.0, note: "warm-up at 20 rad/s and 0.2 N m", load: {constant_torque: 0.2}}
