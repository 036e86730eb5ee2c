"""What the driver node takes, declared: its parameters, the fields of its input topics and of InjectFault.

Every input of ``twm_driver`` is a :class:`~twm_interface.Field` here (kind, unit, allowed range, meaning):
:data:`NODE_PARAMETERS` (and the settings, :data:`twm_driver_emu.driver.settings.SETTINGS`),
:data:`DRIVER_COMMAND`, :data:`INJECT_FAULT` with :data:`FAULT_MAGNITUDE`, and the inputs from the motor
(:data:`ELECTRICAL_FEEDBACK`, :data:`TEMPERATURE`, :data:`JOINT_STATE`). :mod:`twm_driver_emu.runtime`
checks through them (for the node and the in-process engine alike); README's tables are printed from them.
"""

import math

from twm_interface import Field, Interface

from .driver import available_presets
from .driver.constants import Injection

#: A DriverCommand may be stamped at most this far ahead of the driver's time [s] (its clock, or the newest
#: feedback stamp if that is later): a later stamp would hold the command watchdog off.
MAX_STAMP_AHEAD = 1.0
#: Largest speed setpoint [rad/s]: three times the fastest no-load speed of any preset's calibration.
MAX_SPEED_SETPOINT = 100.0

NODE_PARAMETERS = Interface("twm_driver", [
    Field("preset", "str", choices=tuple(available_presets()), default="usr60",
          text="driver settings file twm_driver_emu/config/<preset>.yaml; read-only"),
    Field("rotor", "str", default="", text="rotor of the preset (lowest stable frequency, calibration overrides); "
          "empty: the file's default_rotor; read-only"),
    Field("encoder", "bool", default=False, text="use the encoder input (joint_states position): closed speed "
          "loops, encoder stall detection"),
    Field("joint_name", "str", default="", text="joint of joint_states that is the encoder shaft; empty: the first"),
    Field("command_timeout", "float", "s", 0.0, 3600.0, default=0.5, text="output off (state TIMEOUT) without a "
          "DriverCommand for this long; 0: no watchdog"),
    Field("command_sync", "bool", default=True, text="with use_sim_time: wait for a DriverCommand stamped >= t "
          "before each control update (lockstep)"),
    Field("command_sync_timeout", "float", "s", 0.0, 86400.0, low_open=True, default=5.0,
          text="stop waiting for the upstream after this long (wall clock)"),
    Field("feedback_timeout", "float", "s", 0.0, 3600.0, default=2.0, text="output off and state FAULT without "
          "ElectricalFeedback for this long (a peer may pause for up to 1 s under load); 0 disables"),
    Field("noise_seed", "int", "", 0, 2**63 - 1, default=0, text="seed of the injected sensor noise; read-only"),
    Field("diagnostics_period", "float", "s", 0.0, 3600.0, default=1.0, text="/diagnostics period between events "
          "(of feedback time); 0: on events only"),
], "the driver node's parameters (its settings are parameters too, named section.key)")
READ_ONLY = ("preset", "rotor", "noise_seed")

#: DriverCommand.msg. ``fixed_frequency`` is bounded by the settings' drive band at run time.
DRIVER_COMMAND = Interface("DriverCommand", [
    Field("enable", "bool", text="output stage on"),
    Field("direction", "int", choices=(-1, 0, 1), text="+1 positive speed, -1 negative, 0 as +1"),
    Field("speed_setpoint", "float", "rad/s", 0.0, MAX_SPEED_SETPOINT, text="speed setpoint magnitude"),
    Field("tracking_mode", "int", choices=(0, 1, 2), text="0 amplitude hold, 1 phase lock, 2 fixed frequency"),
    Field("speed_mode", "int", choices=(0, 1, 2, 3), text="0 open loop, 1 via frequency, 2 via phase, 3 via "
          "amplitude (1-3 need the encoder)"),
    Field("fixed_frequency", "float", "Hz", 1e3, 1e6, also=(0.0,), text="drive frequency of fixed-frequency "
          "tracking, inside the drive band; 0: the settings' default_fixed_hz"),
    Field("header.stamp", "float", "s", 0.0, text=f"the command's time (0: its arrival), at most "
          f"{MAX_STAMP_AHEAD:g} s ahead of the driver's"),
], "driver_command: what the user's control software asks")

#: InjectFault.srv's request; the magnitude's range depends on the fault (:data:`FAULT_MAGNITUDE`).
INJECT_FAULT = Interface("InjectFault", [
    Field("fault", "int", choices=tuple(int(k) for k in Injection), text="0 sensor_disconnected, 1 sensor_noisy, "
          "2 supply_sag, 3 phase_lost, 4 amplifier_fault"),
    Field("active", "bool", text="inject (true) or clear (false; the magnitude is not used)"),
    Field("magnitude", "float", text="per fault, see below"),
], "inject or clear a drive-electronics fault")
FAULT_MAGNITUDE = {
    Injection.SENSOR_DISCONNECTED: Field("magnitude", "float", "", 0.0, 0.0, text="none"),
    Injection.SENSOR_NOISY: Field("magnitude", "float", "V", 0.0, 100.0, low_open=True, text="noise std"),
    Injection.SUPPLY_SAG: Field("magnitude", "float", "", 0.0, 1.0, text="fraction of nominal lost"),
    Injection.PHASE_LOST: Field("magnitude", "int", choices=(0, 1), text="0: phase A, 1: phase B"),
    Injection.AMPLIFIER_FAULT: Field("magnitude", "float", "", 0.0, 0.0, text="none"),
}

#: The motor's outputs the driver reads (what a real driver measures).
ELECTRICAL_FEEDBACK = Interface("ElectricalFeedback", [
    Field("sensor_available", "bool", text="the motor has a sensor electrode"),
    Field("sensor_amplitude", "float", "V", 0.0, 1e4, nan="not available", text="sensor-electrode amplitude (peak)"),
    Field("sensor_phase", "float", "rad", -math.pi, math.pi, nan="not available", text="sensor phase to phase A"),
    Field("current_amplitude_a", "float", "A", 0.0, 1e3, text="phase A current (peak)"),
    Field("current_phase_a", "float", "rad", -math.pi, math.pi, text="phase A current phase"),
    Field("current_amplitude_b", "float", "A", 0.0, 1e3, text="phase B current (peak)"),
    Field("current_phase_b", "float", "rad", -math.pi, math.pi, text="phase B current phase"),
    Field("input_power", "float", "W", -1e5, 1e5, text="real electrical input power"),
], "electrical_feedback: one control update per message")
TEMPERATURE = Interface("Temperature", [
    Field("temperature", "float", "degC", -273.15, 1000.0, text="the motor's temperature sensor"),
], "temperature: derating and temperature compensation")
JOINT_STATE = Interface("JointState", [
    Field("position", "float", "rad", -1e9, 1e9, text="encoder shaft position (of joint_name)"),
], "joint_states: the encoder, when parameter encoder is true")

#: The driver's topics and services for README: (name, type, from -> to, content).
TOPICS = (
    ("/twm/driver_command", "twm_msgs/msg/DriverCommand", "user -> driver", "enable, direction, speed setpoint "
     "[rad/s], tracking and speed modes, fixed frequency [Hz]"),
    ("/twm/driver_status", "twm_msgs/msg/DriverStatus", "driver -> anyone", "state, applied output, setpoints and "
     "measurements, resonance estimate, frequency floor, supply, motor temperature, fault flags and active faults"),
)
SERVICES = (
    ("/twm/inject_fault", "twm_msgs/srv/InjectFault", "driver", "inject or clear a drive-electronics fault (sensor "
     "open/noisy, supply sag, phase lost, amplifier trip); clearing also resets its latch"),
)
#: The inputs by topic or service name, with their declarations (for README's table of input fields).
INPUTS = (("/twm/driver_command", DRIVER_COMMAND), ("/twm/inject_fault", INJECT_FAULT))
