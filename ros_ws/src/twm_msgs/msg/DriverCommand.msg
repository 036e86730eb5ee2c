# What the user's control software asks of the driver (user -> driver).

# tracking_mode values: how the driver places the drive frequency relative to resonance
uint8 TRACK_AMPLITUDE_HOLD = 0   # Shinsei-style: integral loop on the sensor amplitude moves the frequency
uint8 TRACK_PHASE_LOCK = 1       # lock the sensor-to-phase-A phase at the preset's target
uint8 TRACK_FIXED_FREQUENCY = 2  # open loop at fixed_frequency (the thesis's laboratory rack)

# speed_mode values: how speed_setpoint acts
uint8 SPEED_OPEN_LOOP = 0        # speed_setpoint maps to the tracking target (amplitude hold: the sensor
                                 # amplitude target; as on the Shinsei driver, speed follows amplitude)
uint8 SPEED_VIA_FREQUENCY = 1    # closed speed loop (encoder) acting on the drive frequency
uint8 SPEED_VIA_PHASE = 2        # closed speed loop (encoder) acting on the phase difference
uint8 SPEED_VIA_AMPLITUDE = 3    # closed speed loop (encoder) acting on the voltage amplitude

std_msgs/Header header

# Output stage on (true) or off (false).
bool enable
# +1: positive speed (phase_b = +pi/2), -1: negative speed (phase_b = -pi/2). 0 is treated as +1.
int8 direction
# Speed setpoint magnitude [rad/s], >= 0.
float64 speed_setpoint
uint8 tracking_mode
uint8 speed_mode
# Drive frequency for TRACK_FIXED_FREQUENCY [Hz]; ignored otherwise.
float64 fixed_frequency
