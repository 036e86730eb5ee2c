"""What the motor simulator reports at an instant: one SI record mirroring the model's output messages.

:meth:`~.transient.MotorSimulator.snapshot` fills it; the model node converts it to ``MotorState`` (ground
truth), ``ElectricalFeedback`` (:class:`Terminals`), ``JointState`` and ``Temperature``, and the in-process
engine records it the same way. Temperatures are in kelvin here (degC only in the messages).
"""

from dataclasses import dataclass

from ..steady_state.performance import Losses

#: Solver states of :attr:`MotorSnapshot.status`; the messages' ``MotorState.SOLVER_<NAME>`` constants in
#: upper case.
SOLVER_STATES = ("ok", "stalled", "unpowered", "degraded", "failed")


@dataclass(frozen=True, slots=True)
class Terminals:
    """What electronics measure at the terminals (``ElectricalFeedback``), phases relative to phase A's voltage.

    Attributes
    ----------
    sensor_available : bool
        The stator has a sensor electrode.
    sensor_amplitude, sensor_phase : float
        Open-circuit sensor-electrode voltage (2.61) [V peak] and phase [rad]; NaN without a sensor.
    current_amplitude_a, current_phase_a, current_amplitude_b, current_phase_b : float
        Phase currents (2.74) [A peak] and their phases [rad].
    input_power : float
        Real electrical input power (5.18) [W], its mean over the last step (a publish period).
    """

    sensor_available: bool
    sensor_amplitude: float
    sensor_phase: float
    current_amplitude_a: float
    current_phase_a: float
    current_amplitude_b: float
    current_phase_b: float
    input_power: float


@dataclass(frozen=True, slots=True)
class MotorSnapshot:
    """The motor at time ``t`` [s], SI units, temperatures in K.

    Shaft: ``speed`` [rad/s], ``position`` [rad], ``load_torque`` (opposing positive speed) and
    ``interface_torque`` (the contact's, 2.41; the joint's effort) [N m]. Powers [W], means over the last
    step (a publish period; what a power meter shows): ``input_power`` (5.18), ``output_power`` = load torque
    × speed, ``efficiency`` (2.67; 0 unless both are positive), ``losses`` (5.40). Waves:
    ``stator_amplitude``, ``rotor_amplitude`` [m] (out of plane at the mean contact radius, both travelling
    components), ``standing_wave_ratio`` |a₋|/|a₊| (or its inverse: the minor over the major wave), the
    modal pairs (Z_c, Z_s) ``stator_modal``, ``rotor_modal`` [m kg^½], ``rotor_height`` [m] (2.39),
    ``contact_fraction`` and ``stick_fraction`` of the contact annulus. Frequencies [Hz]: ``drive_frequency``,
    ``stator_resonance`` and ``rotor_resonance`` (updated eigenvalues at the present temperatures, mean of the
    pair). ``held``: unpowered, static friction holds the shaft (Karnopp). ``status``: one of
    :data:`SOLVER_STATES`. ``terminals``: :class:`Terminals`.
    """

    t: float
    speed: float
    position: float
    load_torque: float
    interface_torque: float
    input_power: float
    output_power: float
    efficiency: float
    losses: Losses
    stator_amplitude: float
    rotor_amplitude: float
    standing_wave_ratio: float
    stator_modal: tuple
    rotor_modal: tuple
    rotor_height: float
    contact_fraction: float
    stick_fraction: float
    drive_frequency: float
    stator_resonance: float
    rotor_resonance: float
    stator_temperature: float
    rotor_temperature: float
    housing_temperature: float
    ambient_temperature: float
    held: bool
    status: str
    terminals: Terminals
