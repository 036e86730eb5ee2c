# What the driver is doing (driver -> anyone).

# state values
uint8 STATE_DISABLED = 0       # output off
uint8 STATE_SWEEPING = 1       # start-up: sweeping down from the start frequency toward the target
uint8 STATE_TRACKING = 2       # holding the tracking target
uint8 STATE_REVERSING = 3      # ramping through zero speed to change direction
uint8 STATE_PULLOUT_RECOVERY = 4  # pull-out detected: jumped back up, re-sweeping
uint8 STATE_DERATED = 5        # over-temperature: output reduced
uint8 STATE_FAULT = 6          # a fault stops the output (see active_faults)
uint8 STATE_TIMEOUT = 7        # no DriverCommand within the command timeout: output off
uint8 STATE_IDLE = 8           # enabled with a setpoint below the stop threshold: output ramped to zero, held

# fault bits (fault_flags) and their names in active_faults
uint32 FAULT_SENSOR_DISCONNECTED = 1
uint32 FAULT_SENSOR_NOISY = 2
uint32 FAULT_SUPPLY_SAG = 4
uint32 FAULT_PHASE_LOST = 8
uint32 FAULT_AMPLIFIER = 16
uint32 FAULT_OVER_TEMPERATURE = 32
uint32 FAULT_STALL = 64
uint32 FAULT_PULLOUT = 128

std_msgs/Header header

uint8 state
# Human-readable state, e.g. "tracking".
string state_name
uint8 tracking_mode
uint8 speed_mode

# Applied output (what the DriveCommand carries).
float64 frequency        # [Hz]
float64 amplitude_a      # [V peak]
float64 amplitude_b      # [V peak]
float64 phase_b          # [rad]

# Setpoints and measurements.
float64 speed_setpoint            # [rad/s], signed by direction
float64 speed_measured            # [rad/s] from the encoder; NaN without encoder
float64 sensor_amplitude_target   # [V peak]; NaN when the mode has none
float64 sensor_amplitude          # [V peak] as measured; NaN when not available
float64 sensor_phase              # [rad] as measured; NaN when not available
float64 resonance_estimate        # driver's estimate of the stator resonance [Hz]; NaN before it has one
float64 frequency_floor           # lowest frequency the driver allows now [Hz]

# Supply.
float64 supply_voltage   # DC bus [V] after sag
float64 supply_current   # DC bus current [A]
float64 motor_temperature  # from the motor's temperature sensor [degC]; NaN when none

uint32 fault_flags
string[] active_faults
