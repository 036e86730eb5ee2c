made_by: bags/make_example_bag.py
scenario: example
mode: stepping
code_fingerprint: 259dba07ea547143fda2e5a0d9da281e48f49f7ba5846bda770a67752ac96de8
duration_s: 6.0
messages: 4229
mcap_bytes: 356420
model_parameters:
  preset: usr60
  ambient_temperature: 30.0
  cooling: forced_air
  cooling_air_temperature: 30.0
  mode: stepping
  step_sync: true
driver_parameters:
  preset: usr60
  use_sim_time: true
  command_sync: true
