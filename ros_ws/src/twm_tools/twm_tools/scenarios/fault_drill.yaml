# Fault drill: every drive-electronics fault injected and cleared in turn while the USR60 runs, to check
# what the driver reports (DriverStatus state and fault flags, diagnostics) and how it recovers.
schema: twm-scenario/1
name: fault_drill
description: USR60 with the Shinsei-style driver - supply sag, noisy and open sensor, phase lost, amplifier trip
duration: 36.0
model:
  preset: usr60
  ambient_temperature: 30.0
  cooling: forced_air
  cooling_air_temperature: 30.0
driver:
  preset: usr60
steps:
  - {enable: true, direction: 1, speed: 15.0, tracking: amplitude_hold, speed_mode: open_loop}
  - {at: 4.0, note: "supply sag 30 %", fault: {inject: supply_sag, magnitude: 0.3}}
  - {at: 7.0, fault: {clear: supply_sag}}
  - {at: 10.0, note: "noisy sensor signal", fault: {inject: sensor_noisy, magnitude: 2.0}}
  - {at: 13.0, fault: {clear: sensor_noisy}}
  - {at: 16.0, note: "sensor wire open", fault: {inject: sensor_disconnected}}
  - {at: 19.0, fault: {clear: sensor_disconnected}}
  - {at: 20.0, enable: false}
  - {at: 21.0, enable: true}
  - {at: 24.0, note: "phase B lost", fault: {inject: phase_lost, magnitude: 1.0}}
  - {at: 27.0, fault: {clear: phase_lost}}
  - {at: 28.0, enable: false}
  - {at: 29.0, enable: true}
  - {at: 31.0, note: "amplifier trip", fault: {inject: amplifier_fault}}
  - {at: 33.0, fault: {clear: amplifier_fault}, enable: false}
  - {at: 34.0, enable: true}
