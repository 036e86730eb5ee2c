made_by: bags/make_example_bag.py
scenario: example
mode: stepping
code_fingerprint: dc33cb42b18bbd997ab868e701a48d0a5fef3eb218e1b854f5a968d48ddbcea5
duration_s: 6.0
messages: 4230
mcap_bytes: 356397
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
