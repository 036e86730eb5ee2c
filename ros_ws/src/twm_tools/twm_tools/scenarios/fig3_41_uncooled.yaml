# Thesis Figure 3.41, uncooled case: the USR60 with the 0.115" lip rotor, powered by the Shinsei driver
# (sensor-electrode amplitude hold: the drive frequency tracks the falling resonance). The motor warms up
# without cooling; the air valve is opened at the five-minute mark (3.4.2). No load; the speed setting is
# a judgement (the thesis does not give the knob position).
schema: twm-scenario/1
name: fig3_41_uncooled
description: Figure 3.41 warm-up without cooling, air valve opened at 5 min (USR60, 0.115 in rotor, Shinsei driver)
duration: 600.0
model:
  preset: usr60
  rotor: "0.115"
  ambient_temperature: 22.0
  cooling: natural
driver:
  preset: usr60
  rotor: "0.115"
steps:
  - {note: "driver on, no cooling", enable: true, direction: 1, speed: 12.0, tracking: amplitude_hold, speed_mode: open_loop}
  - {at: 300.0, note: "air valve opened (forced-air cooling)", cooling: forced_air}
