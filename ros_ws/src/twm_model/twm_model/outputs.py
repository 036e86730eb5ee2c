"""The model's output messages as field → value mappings, from a :class:`MotorSnapshot` (SI, kelvin).

One source for what each published field holds: the ``twm_model`` node sets these on its messages, the
in-process engine serialises them straight to the bag. Conversions happen here and nowhere else: kelvin to
degC, the solver state name to its ``MotorState.SOLVER_*`` constant, complex modal pairs to (Re, Im) lists.
"""

from twm_msgs.msg import MotorState

from .runtime import KELVIN

#: ``MotorState.solver_status`` of each :data:`~twm_model.physics.realtime.snapshot.SOLVER_STATES` name.
SOLVER_STATUS = {name: getattr(MotorState, f"SOLVER_{name.upper()}") for name in
                 ("ok", "stalled", "unpowered", "degraded", "failed")}
#: ``Temperature.header.frame_id``: the stator-hub thermocouple (3.4.2).
TEMPERATURE_FRAME = "stator_hub"


def _pair(z):
    return [z[0].real, z[0].imag, z[1].real, z[1].imag]


def motor_state(s):
    """``twm_msgs/MotorState`` fields (all but the header) of snapshot ``s``."""
    losses = s.losses
    return {
        "speed": s.speed, "position": s.position, "load_torque": s.load_torque,
        "interface_torque": s.interface_torque, "input_power": s.input_power, "output_power": s.output_power,
        "efficiency": s.efficiency, "loss_dielectric": losses.dielectric, "loss_piezoelectric": losses.piezoelectric,
        "loss_stator": losses.stator, "loss_rotor": losses.rotor, "loss_polymer_normal": losses.polymer_normal,
        "loss_polymer_shear": losses.polymer_shear, "loss_friction": losses.friction,
        "stator_amplitude": s.stator_amplitude, "rotor_amplitude": s.rotor_amplitude,
        "standing_wave_ratio": s.standing_wave_ratio, "stator_modal": _pair(s.stator_modal),
        "rotor_modal": _pair(s.rotor_modal), "rotor_height": s.rotor_height, "contact_fraction": s.contact_fraction,
        "stick_fraction": s.stick_fraction, "drive_frequency": s.drive_frequency,
        "stator_resonance": s.stator_resonance, "rotor_resonance": s.rotor_resonance,
        "stator_temperature": s.stator_temperature - KELVIN, "rotor_temperature": s.rotor_temperature - KELVIN,
        "housing_temperature": s.housing_temperature - KELVIN, "ambient_temperature": s.ambient_temperature - KELVIN,
        "solver_status": SOLVER_STATUS[s.status],
    }


def electrical_feedback(s):
    """``twm_msgs/ElectricalFeedback`` fields (all but the header) of snapshot ``s``."""
    t = s.terminals
    return {
        "sensor_available": t.sensor_available, "sensor_amplitude": t.sensor_amplitude,
        "sensor_phase": t.sensor_phase, "current_amplitude_a": t.current_amplitude_a,
        "current_phase_a": t.current_phase_a, "current_amplitude_b": t.current_amplitude_b,
        "current_phase_b": t.current_phase_b, "input_power": t.input_power,
    }


def joint_state(s, joint_name):
    """``sensor_msgs/JointState`` fields (all but the header): the shaft as joint ``joint_name``."""
    return {"name": [joint_name], "position": [s.position], "velocity": [s.speed], "effort": [s.interface_torque]}


def temperature(s):
    """``sensor_msgs/Temperature`` fields (all but the header stamp): the stator-hub sensor [degC]."""
    return {"temperature": s.stator_temperature - KELVIN, "variance": 0.0}


def diagnostic_status(d):
    """``diagnostic_msgs/DiagnosticStatus`` fields of a :class:`~twm_model.runtime.Diagnostic`; ``values`` as
    (key, value) pairs."""
    return {"level": bytes([d.level]), "name": d.name, "message": d.message, "hardware_id": d.hardware_id,
            "values": list(d.values.items())}
