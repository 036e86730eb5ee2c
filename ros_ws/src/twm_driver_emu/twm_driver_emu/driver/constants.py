"""Numeric codes of the driver's states, modes and faults.

They mirror the constants of ``twm_msgs/DriverCommand``, ``twm_msgs/DriverStatus`` and
``twm_msgs/srv/InjectFault`` (the pure core must not import message packages; a node test checks that the
values agree).
"""

from enum import IntEnum, IntFlag


class State(IntEnum):
    """DriverStatus.state."""

    DISABLED = 0
    SWEEPING = 1
    TRACKING = 2
    REVERSING = 3
    PULLOUT_RECOVERY = 4
    DERATED = 5
    FAULT = 6
    TIMEOUT = 7


STATE_NAMES = {
    State.DISABLED: "disabled",
    State.SWEEPING: "sweeping",
    State.TRACKING: "tracking",
    State.REVERSING: "reversing",
    State.PULLOUT_RECOVERY: "pullout_recovery",
    State.DERATED: "derated",
    State.FAULT: "fault",
    State.TIMEOUT: "timeout",
}


class TrackingMode(IntEnum):
    """DriverCommand.tracking_mode."""

    AMPLITUDE_HOLD = 0
    PHASE_LOCK = 1
    FIXED_FREQUENCY = 2


class SpeedMode(IntEnum):
    """DriverCommand.speed_mode."""

    OPEN_LOOP = 0
    VIA_FREQUENCY = 1
    VIA_PHASE = 2
    VIA_AMPLITUDE = 3


class Fault(IntFlag):
    """DriverStatus.fault_flags bits."""

    NONE = 0
    SENSOR_DISCONNECTED = 1
    SENSOR_NOISY = 2
    SUPPLY_SAG = 4
    PHASE_LOST = 8
    AMPLIFIER = 16
    OVER_TEMPERATURE = 32
    STALL = 64
    PULLOUT = 128


#: Names of the fault bits as they appear in DriverStatus.active_faults, lowest bit first.
FAULT_NAMES = {
    Fault.SENSOR_DISCONNECTED: "sensor_disconnected",
    Fault.SENSOR_NOISY: "sensor_noisy",
    Fault.SUPPLY_SAG: "supply_sag",
    Fault.PHASE_LOST: "phase_lost",
    Fault.AMPLIFIER: "amplifier",
    Fault.OVER_TEMPERATURE: "over_temperature",
    Fault.STALL: "stall",
    Fault.PULLOUT: "pullout",
}


class Injection(IntEnum):
    """InjectFault.Request.fault."""

    SENSOR_DISCONNECTED = 0
    SENSOR_NOISY = 1
    SUPPLY_SAG = 2
    PHASE_LOST = 3
    AMPLIFIER_FAULT = 4


_FAULT_BITS = tuple((int(bit), name) for bit, name in FAULT_NAMES.items())


def fault_names(flags):
    """The active_faults list of a fault bit mask, lowest bit first."""
    flags = int(flags)
    return [name for bit, name in _FAULT_BITS if flags & bit] if flags else []
