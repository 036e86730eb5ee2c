made_by: bags/make_example_bag.py
scenario: example
mode: stepping
code_fingerprint: 1b8c73e078558fd4f710283a3f689ba77481d8340b4e22c37d9c6832d752a77f
duration_s: 6.0
messages: 4229
mcap_bytes: 355693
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
