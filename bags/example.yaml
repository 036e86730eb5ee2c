made_by: bags/make_example_bag.py
scenario: example
mode: stepping
code_fingerprint: 037922c6f98fdbddeaddeda77546bcb4742f356e7dc16c0e081682a71b748030
duration_s: 6.0
messages: 4230
mcap_bytes: 357331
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
