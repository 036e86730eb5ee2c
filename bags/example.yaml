made_by: bags/make_example_bag.py
scenario: example
mode: stepping
code_fingerprint: 4766401c4b5713fa82b7ed51b7dddf7c36af9b63c3be24244056d38ee5e99e0b
duration_s: 6.0
messages: 4230
mcap_bytes: 356829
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
