made_by: bags/make_example_bag.py
scenario: example
mode: stepping
code_fingerprint: 0103c48138d349bfd1dc9fe0d61737fe2cfa00746d1378bd64d4a62a3bf21d95
duration_s: 6.0
messages: 4234
mcap_bytes: 359291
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
