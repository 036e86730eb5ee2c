made_by: bags/make_example_bag.py
scenario: example
mode: stepping
code_fingerprint: d6d60afb68428f7fbf16b2afe10983f23e77db5b615b2aaf1a427a60d7737ead
duration_s: 6.0
messages: 4230
mcap_bytes: 358385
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
