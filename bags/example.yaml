made_by: bags/make_example_bag.py
scenario: example
mode: stepping
code_fingerprint: c2181c39202e305094495ca2d15b3f91109570f4a5925472212445873139b577
duration_s: 6.0
messages: 4230
mcap_bytes: 357591
model_parameters:
  preset: usr60
  ambient_temperature: 30.0
  cooling: forced_air
  cooling_air_temperature: 30.0
  mode: stepping
  step_sync: true
  step_sync_timeout: 120.0
driver_parameters:
  preset: usr60
  use_sim_time: true
  command_sync: true
  command_sync_timeout: 120.0
