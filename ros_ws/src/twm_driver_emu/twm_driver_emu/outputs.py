"""The driver's output messages as field -> value mappings, from an :class:`Update` (SI).

One source for what each published field holds: the ``twm_driver`` node sets these on its messages, the
in-process engine serialises them straight to the bag.
"""

from twm_driver_emu.runtime import diagnostic_values

#: DriverStatus fields carried as float64, in the message's order.
STATUS_FLOATS = (
    "frequency", "amplitude_a", "amplitude_b", "phase_b", "speed_setpoint", "speed_measured",
    "sensor_amplitude_target", "sensor_amplitude", "sensor_phase", "resonance_estimate", "frequency_floor",
    "supply_voltage", "supply_current", "motor_temperature",
)  # fmt: skip


def drive_command(applied):
    """``twm_msgs/DriveCommand`` fields (all but the header; no voltage harmonics) of an Applied output."""
    return {"enable": bool(applied.enable), "amplitude_a": float(applied.amplitude_a),
            "amplitude_b": float(applied.amplitude_b), "frequency": float(applied.frequency),
            "phase_b": float(applied.phase_b)}


def driver_status(status):
    """``twm_msgs/DriverStatus`` fields (all but the header) of a Status."""
    return {"state": int(status.state), "state_name": status.state_name, "tracking_mode": int(status.tracking_mode),
            "speed_mode": int(status.speed_mode), **{name: float(getattr(status, name)) for name in STATUS_FLOATS},
            "fault_flags": int(status.fault_flags), "active_faults": list(status.active_faults)}


def diagnostic_status(status, node_name, preset):
    """``diagnostic_msgs/DiagnosticStatus`` fields of a Status; ``values`` as (key, value) pairs."""
    return {"level": bytes([status.level]), "name": f"{node_name}: driver", "message": status.message,
            "hardware_id": f"{preset}-driver-emu", "values": list(diagnostic_values(status).items())}
