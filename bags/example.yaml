made_by: bags/make_example_bag.py
scenario: example
mode: stepping
code_fingerprint: 0ae97df7d46f6e2ae8f9954218955923b8c53ff3cfe473072e4b2a7660eb6045
duration_s: 6.0
messages: 4230
mcap_bytes: 357094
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
