made_by: bags/make_example_bag.py
scenario: example
mode: stepping
code_fingerprint: cc468dc3a284ed7b78ab9cf5553684e6fcf11192ffce4b9612c4eec70d72310e
duration_s: 6.0
messages: 4230
mcap_bytes: 356740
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
