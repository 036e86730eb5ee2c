# The model's full ground truth (model -> anyone). A real driver never sees this; see ElectricalFeedback.

# solver_status values
uint8 SOLVER_OK = 0          # steady-state contact response evaluated within tolerance
uint8 SOLVER_STALLED = 1     # load exceeds what the contact can carry at this drive: the rotor is stalled
uint8 SOLVER_UNPOWERED = 2   # no drive: the rotor is held or slips by plain friction
uint8 SOLVER_DEGRADED = 3    # operating point outside the evaluated range; the nearest valid point is used
uint8 SOLVER_FAILED = 4      # no valid contact response; forces set to zero, see diagnostics

std_msgs/Header header

# Rotor angular velocity [rad/s]; positive toward +theta (right-handed about the stator-to-rotor axis).
float64 speed
# Shaft angle [rad], unwrapped (integrates speed).
float64 position
# Torque applied by the load [N m], positive opposing positive speed.
float64 load_torque
# Friction torque of the stator on the rotor [N m], positive driving positive speed.
float64 interface_torque

# Real (time-averaged) electrical input power [W] (2.75).
float64 input_power
# Mechanical output power load_torque * speed [W] (2.68).
float64 output_power
# output_power / input_power [-]; 0 when input_power <= 0.
float64 efficiency

# Loss breakdown (5.40) [W]. Electrical losses in the piezoceramic:
float64 loss_dielectric       # dielectric loss, tan(delta) (5.21)
float64 loss_piezoelectric    # piezoelectric-coupling loss, Q_p of d31 (difference of 2.74 and 5.23)
# Mechanical losses:
float64 loss_stator           # stator vibration damping (5.24)
float64 loss_rotor            # rotor vibration damping (5.28)
float64 loss_polymer_normal   # polymer normal deformation (5.34)
float64 loss_polymer_shear    # polymer shear deformation (5.35)
float64 loss_friction         # friction slip (5.36)

# Stator traveling-wave amplitude of w at the mean contact radius [m peak].
float64 stator_amplitude
# Rotor wave amplitude of w at the mean contact radius [m peak].
float64 rotor_amplitude
# Backward/forward wave amplitude ratio of the stator wave [-]; 0 for a pure traveling wave, 1 for standing.
float64 standing_wave_ratio
# Stator modal phasors [Re Zc, Im Zc, Re Zs, Im Zs] of the B0,N pair, fundamental [m kg^0.5].
float64[4] stator_modal
# Rotor modal phasors [Re Zc, Im Zc, Re Zs, Im Zs], fundamental [m kg^0.5].
float64[4] rotor_modal
# Rigid-body rotor height relative to touching-at-rest [m] (negative: pressed into the polymer).
float64 rotor_height

# Fraction of the contact annulus and period in contact [-].
float64 contact_fraction
# Fraction of the in-contact area and period that sticks rather than slips [-].
float64 stick_fraction

# Drive frequency applied [Hz].
float64 drive_frequency
# Stator B0,N resonance at the present temperature (mean of the pair) [Hz].
float64 stator_resonance
# Rotor B0,N resonance at the present temperature [Hz].
float64 rotor_resonance

# Lumped temperatures [degC].
float64 stator_temperature
float64 rotor_temperature
float64 housing_temperature
float64 ambient_temperature

uint8 solver_status
