made_by: bags/make_example_bag.py
scenario: example
mode: stepping
code_fingerprint: 833839fb1044f897485a79d4a15e8e54b0fd1454efa731667f67cd33c6e2bb7d
duration_s: 6.0
messages: 4230
mcap_bytes: 357898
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
