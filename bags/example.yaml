made_by: bags/make_example_bag.py
scenario: example
mode: stepping
duration_s: 6.0
messages: 4225
mcap_bytes: 293758
model_parameters:
  preset: usr60
  ambient_temperature: 30.0
  cooling: forced_air
  cooling_air_temperature: 30.0
driver_parameters:
  preset: usr60
