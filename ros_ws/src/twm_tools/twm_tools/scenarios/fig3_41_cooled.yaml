# Thesis Figure 3.41, cooled case: as fig3_41_uncooled but with forced-air cooling from the start; the
# thesis's motor "quickly stabilized within the first four or five minutes at around 30 C" (3.4.2).
schema: twm-scenario/1
name: fig3_41_cooled
description: Figure 3.41 warm-up with forced-air cooling from the start (USR60, 0.115 in rotor, Shinsei driver)
duration: 600.0
model:
  preset: usr60
  rotor: "0.115"
  ambient_temperature: 22.0
  cooling: forced_air
driver:
  preset: usr60
  rotor: "0.115"
steps:
  - {note: "driver on, forced-air cooling", enable: true, direction: 1, speed: 12.0, tracking: amplitude_hold, speed_mode: open_loop}
