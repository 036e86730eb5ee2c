# Only what real drive electronics can measure at the motor terminals (model -> driver).
# Phases are of the fundamental, relative to the phase-A voltage fundamental, in (-pi, pi].

std_msgs/Header header

# false when the motor has no sensor electrode (two-sided prototype) or it is disconnected.
bool sensor_available
# Open-circuit sensor-electrode voltage amplitude [V peak]; NaN when not available.
float64 sensor_amplitude
# Phase of the sensor voltage relative to the phase-A voltage [rad]; NaN when not available.
float64 sensor_phase

# Phase currents (2.73)-(2.74) [A peak] and their phases relative to the phase-A voltage [rad].
float64 current_amplitude_a
float64 current_phase_a
float64 current_amplitude_b
float64 current_phase_b

# Real electrical input power drawn by the motor [W].
float64 input_power
