made_by: bags/make_example_bag.py
scenario: example
mode: stepping
code_fingerprint: 790b90c65ad405d086a8194dd7e4738551fb028982991484f90bf70d5ad2d29d
duration_s: 6.0
messages: 4229
mcap_bytes: 354381
model_parameters:
  preset: usr60
  ambient_temperature: 30.0
  cooling: forced_air
  cooling_air_temperature: 30.0
  mode: stepping
  step_sync: true
driver_parameters:
  preset: usr60
  use_sim_time: true
  command_sync: true
