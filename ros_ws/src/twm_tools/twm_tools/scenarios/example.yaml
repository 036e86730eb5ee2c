# The short run behind bags/example/ (made by bags/make_example_bag.py): start-up, a speed step and a load
# step on the USR60 with the Shinsei-style driver. Small on purpose: the bag is kept in the repository and
# used by the replay and view tests.
schema: twm-scenario/1
name: example
description: USR60 + Shinsei-style driver - start-up, a speed step, a load step (the bags/example run)
duration: 6.0
model:
  preset: usr60
  ambient_temperature: 30.0
  cooling: forced_air
  cooling_air_temperature: 30.0
driver:
  preset: usr60
steps:
  - {enable: true, direction: 1, speed: 10.0, tracking: amplitude_hold, speed_mode: open_loop}
  - {at: 3.0, speed: 18.0}
  - {at: 4.5, load: {constant_torque: 0.2}}
