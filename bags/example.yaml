made_by: bags/make_example_bag.py
scenario: example
mode: stepping
code_fingerprint: acc01e13e7b6d0ed12d39b6c456ca9d5fe2813f78f6c436f2bdcb082fb2bee0f
duration_s: 6.0
messages: 4230
mcap_bytes: 357117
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
