# What the drive electronics apply to the motor terminals (driver -> model).
# The fundamental of phase A is v_a(t) = amplitude_a * cos(2*pi*frequency*t);
# phase B is v_b(t) = amplitude_b * cos(2*pi*frequency*t + phase_b).

std_msgs/Header header

# false: amplifier output off (both phases 0 V); the motor then holds by friction.
bool enable

# Fundamental voltage amplitude of phase A [V peak], >= 0.
float64 amplitude_a
# Fundamental voltage amplitude of phase B [V peak], >= 0.
float64 amplitude_b
# Common drive frequency [Hz], inside the motor preset's allowed band.
float64 frequency
# Phase of B relative to A [rad], in (-pi, pi]. +pi/2 drives toward positive speed, -pi/2 toward negative.
float64 phase_b

# Optional voltage harmonics (drive electronics that are not pure sinusoids). Each list has one entry per
# element of harmonic_orders (odd integers >= 3); empty lists mean pure sinusoids.
uint8[] harmonic_orders
# Harmonic amplitude of phase A [V peak].
float64[] harmonic_amplitude_a
# Harmonic phase of phase A relative to its fundamental at t = 0 [rad].
float64[] harmonic_phase_a
# Harmonic amplitude of phase B [V peak].
float64[] harmonic_amplitude_b
# Harmonic phase of phase B relative to phase A's fundamental at t = 0 [rad].
float64[] harmonic_phase_b
