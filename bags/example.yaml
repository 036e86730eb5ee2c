made_by: bags/make_example_bag.py
scenario: example
mode: stepping
code_fingerprint: 717427b146d01afadf987ca29293008fcf4bf5e1492604c4aa850cf762b84ef8
duration_s: 6.0
messages: 4230
mcap_bytes: 356843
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
