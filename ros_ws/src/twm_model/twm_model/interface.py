"""What the model node takes, declared: its parameters, the fields of its input topics and service requests.

Every input of ``twm_model`` is a :class:`~twm_interface.Field` here (kind, unit, allowed range, meaning):
:data:`PARAMETERS`, :data:`DRIVE_COMMAND`, :data:`LOAD_TORQUE`, :data:`SET_LOAD` and :data:`RESET`, with the
checks of parameter sets (:func:`check_parameters` at run time, :func:`start_parameters` at start-up, without
loading a map). :mod:`twm_model.runtime` checks through them (the node, the in-process engine and the
scenario parser all go through the runtime or these), and README's tables are printed from them
(``python -m twm_tools.interface_tables``). Units are SI, temperatures degC as in the messages.
:data:`ENVELOPE` bounds the motor's state itself: a state beyond it (a load that backdrives the rotor without
limit, say) stops the model.
"""

import math
from dataclasses import replace

from twm_interface import Field, Interface, Refused, did_you_mean

from .physics.structure.presets import list_presets, load_preset

#: Largest drive amplitude accepted [V peak] (the Shinsei driver's ~150 V_p with margin; Table 5.1 ends at 200).
MAX_AMPLITUDE = 400.0
#: Largest load torque [N m]: ten times the USR60's measured stall torque (0.5 N m, Table 4.1).
MAX_LOAD_TORQUE = 5.0
#: Largest motor time a run may ask for (``duration``) [s]: 24 h.
MAX_DURATION = 86400.0
#: Stepping: a DriveCommand may be stamped at most this far ahead of the model's time [s] (a stamp further
#: ahead would answer the lockstep for steps not yet run).
MAX_STAMP_AHEAD = 1.0
#: Ambient and cooling-air temperatures [degC] the model accepts (its maps cover 20-100 degC of rotor
#: temperature; below 20 degC the contact tables are clamped and the status says degraded).
TEMPERATURE_RANGE = (-40.0, 100.0)

_TORQUE = dict(kind="float", unit="N m", low=-MAX_LOAD_TORQUE, high=MAX_LOAD_TORQUE)
#: SetLoad.srv's request; the ``load_*`` parameters are the same fields.
SET_LOAD = Interface("SetLoad", [
    Field("constant_torque", **_TORQUE, default=0.0, text="constant load torque (positive opposes positive speed)"),
    Field("viscous", "float", "N m s/rad", 0.0, 100.0, default=0.0, text="viscous load coefficient"),
    Field("stiffness", "float", "N m/rad", 0.0, 10.0, default=0.0, text="spring stiffness"),
    Field("spring_zero", "float", "rad", -1e6, 1e6, default=0.0, text="spring zero position"),
    Field("use_topic", "bool", default=False, text="add the torque received on load_torque"),
    Field("inertia", "float", "kg m^2", 0.0, 1.0, default=0.0, text="load inertia added to the rotor's"),
], "shaft load: constant + viscous x speed + stiffness x (position - spring_zero) [+ load_torque]")
#: ``load_*`` parameter -> SetLoad field.
LOAD_PARAMETERS = {f"load_{'use_topic' if f.name == 'use_topic' else f.name}": f.name for f in SET_LOAD}

#: The node's parameters. ``phase``: ``fixed`` (start-up only, refused later), ``runtime`` (may change at run
#: time), ``startup`` (read once at start-up; a later change is refused, as it would do nothing).
PARAMETERS = Interface("twm_model", [
    Field("preset", "str", default="usr60", text="motor preset (usr60, mock_shinsei, one_sided, two_sided) or a "
          "preset YAML path"),
    Field("rotor", "str", default="", text="rotor of the preset's array; empty: the preset's default (usr60: nom)"),
    Field("ideal_wave", "bool", default=False, text="degenerate, aligned modes (no mode split, no mode rotation)"),
    Field("ambient_temperature", "float", "degC", *TEMPERATURE_RANGE, default=22.0, text="ambient temperature"),
    Field("cooling", "str", choices=("natural", "forced_air"), default="natural", text="cooling of the housing"),
    Field("cooling_air_temperature", "float", "degC", *TEMPERATURE_RANGE, default=15.0,
          text="forced-air inlet temperature"),
    *(replace(SET_LOAD[name], name=param, text="shaft load: " + SET_LOAD[name].text)
      for param, name in LOAD_PARAMETERS.items()),
    Field("physics_rate", "float", "Hz", 100.0, 20000.0, default=1000.0,
          text="physics steps per second; a whole multiple of publish_rate"),
    Field("publish_rate", "float", "Hz", 10.0, 1000.0, default=100.0,
          text="output rate, <= physics_rate (the driver's sampling rate)"),
    Field("joint_name", "str", default="twm_shaft", text="joint name in JointState"),
    Field("command_timeout", "float", "s", 0.0, 3600.0, default=2.0,
          text="drive off after this long without a valid DriveCommand (a peer may pause for up to 1 s under "
          "load); 0 disables"),
    Field("mode", "str", choices=("realtime", "stepping"), default="realtime",
          text="realtime (the ROS clock: wall time, or /clock with use_sim_time) or stepping (owns /clock, as fast "
               "as the machine allows)"),
    Field("step_sync", "bool", default=True, text="stepping: wait for a DriveCommand stamped at the current time "
          "before integrating"),
    Field("step_sync_timeout", "float", "s", 0.0, MAX_DURATION, low_open=True, default=10.0,
          text="stepping: wall-clock wait for that command, then it goes on with the last one"),
    Field("peer_timeout", "float", "s", 0.0, MAX_DURATION, default=30.0,
          text="stepping with step_sync: wall-clock wait at t = 0 for a drive_command publisher and an "
               "electrical_feedback subscriber"),
    Field("duration", "float", "s", 0.0, MAX_DURATION, default=0.0, text="stepping: stop after this much motor "
          "time; 0: never"),
], "the model node's parameters")
RUNTIME_PARAMETERS = ("ambient_temperature", "cooling", "cooling_air_temperature", *LOAD_PARAMETERS,
                      "command_timeout")
FIXED_PARAMETERS = ("preset", "rotor", "ideal_wave", "physics_rate", "publish_rate", "mode")

#: DriveCommand.msg (the driver's output, the model's input). ``frequency`` is bounded by the preset's drive
#: band at run time (:meth:`~twm_interface.Field.within`); amplitudes, frequency and harmonics are checked when
#: ``enable`` is true, only for finiteness when it is false.
DRIVE_COMMAND = Interface("DriveCommand", [
    Field("enable", "bool", text="amplifier output on"),
    Field("amplitude_a", "float", "V", 0.0, MAX_AMPLITUDE, text="fundamental amplitude of phase A (peak)"),
    Field("amplitude_b", "float", "V", 0.0, MAX_AMPLITUDE, text="fundamental amplitude of phase B (peak)"),
    Field("frequency", "float", "Hz", 1.0, 1e6, text="drive frequency, inside the preset's band"),
    Field("phase_b", "float", "rad", -math.pi, math.pi, text="phase of B relative to A (+pi/2: positive speed)"),
    Field("harmonic_orders", "floats", "", 3.0, 255.0, text="odd orders of voltage harmonics (the model uses the "
          "fundamental only)"),
    Field("harmonic_amplitude_a", "floats", "V", 0.0, MAX_AMPLITUDE, text="harmonic amplitudes of A, one per order"),
    Field("harmonic_phase_a", "floats", "rad", -1e3, 1e3, text="harmonic phases of A"),
    Field("harmonic_amplitude_b", "floats", "V", 0.0, MAX_AMPLITUDE, text="harmonic amplitudes of B, one per order"),
    Field("harmonic_phase_b", "floats", "rad", -1e3, 1e3, text="harmonic phases of B"),
    Field("header.stamp", "float", "s", 0.0, text=f"stepping: applies from this time on, at most "
          f"{MAX_STAMP_AHEAD:g} s ahead of the model's; real time: applies on arrival"),
], "drive_command: the terminal voltages")
#: std_msgs/Float64 on load_torque.
LOAD_TORQUE = Interface("load_torque", [
    Field("data", **_TORQUE, text="extra load torque, added while SetLoad.use_topic is true"),
], "load_torque: an external load torque")
#: Reset.srv's request.
RESET = Interface("Reset", [Field("keep_position", "bool", default=False, text="keep the rotor position")],
                  "rotor to rest, temperatures to ambient")

#: Bounds of the motor's state: beyond them the model stops (status failed) until a Reset.
ENVELOPE = {"speed": (-1000.0, 1000.0, "rad/s"), "temperature": (-273.15, 300.0, "degC")}

#: The model's topics and services for README: (name, type, from -> to, content).
TOPICS = (
    ("/twm/drive_command", "twm_msgs/msg/DriveCommand", "driver -> model", "phase A/B voltage amplitudes [V peak], "
     "drive frequency [Hz], phase of B [rad], optional harmonics (the model node uses the fundamental only); "
     "stamped with the feedback sample it answers"),
    ("/twm/electrical_feedback", "twm_msgs/msg/ElectricalFeedback", "model -> driver", "only what terminals show: "
     "sensor-electrode amplitude/phase (NaN without a sensor electrode), phase currents, input power; every "
     "publish period, and the driver runs one control update per message"),
    ("/twm/motor_state", "twm_msgs/msg/MotorState", "model -> anyone", "full ground truth: speed, position, "
     "torques, powers, loss breakdown, wave amplitudes, modal phasors, contact/stick fractions, resonances, "
     "temperatures, solver status"),
    ("/twm/joint_states", "sensor_msgs/msg/JointState", "model -> driver (encoder), anyone", "shaft position "
     "[rad], velocity [rad/s], effort = interface torque [N m]; the driver reads the position only"),
    ("/twm/temperature", "sensor_msgs/msg/Temperature", "model -> driver, anyone", "motor temperature sensor "
     "(stator hub, frame `stator_hub`) [degC]; the driver's derating and temperature compensation"),
    ("/twm/load_torque", "std_msgs/msg/Float64", "user -> model", "extra load torque [N m], added when "
     "`SetLoad.use_topic` (parameter `load_use_topic`) is true"),
)
SERVICES = (
    ("/twm/reset", "twm_msgs/srv/Reset", "model", "rotor to rest, temperatures to ambient (optionally keep "
     "position); clears a failed state"),
    ("/twm/set_load", "twm_msgs/srv/SetLoad", "model", "shaft load: constant + viscous + spring torque, load "
     "inertia, use of `/twm/load_torque`; also sets the `load_*` parameters"),
)
#: The inputs by topic or service name, with their declarations (for README's table of input fields).
INPUTS = (("/twm/drive_command", DRIVE_COMMAND), ("/twm/load_torque", LOAD_TORQUE), ("/twm/set_load", SET_LOAD),
          ("/twm/reset", RESET))


def check_parameters(values):
    """Reason a set of run-time parameter changes is refused (the field, value and allowed range, or why the
    parameter cannot change now), or None when every one is acceptable."""
    for name, value in values.items():
        try:
            PARAMETERS.check(name, value)
        except Refused as exc:
            return str(exc)
        if name in FIXED_PARAMETERS:
            return f"{name} is fixed at start-up"
        if name not in RUNTIME_PARAMETERS:
            return f"{name} is read once at start-up (run-time parameters: {', '.join(RUNTIME_PARAMETERS)})"
    return None


def start_parameters(params):
    """(every parameter's value, the preset) for start parameters ``params`` (missing ones take their
    declared defaults), without loading a map: each value checked against
    :data:`twm_model.PARAMETERS` (unknown names refused with the nearest known one), physics_rate a
    whole multiple of publish_rate, the preset and its rotor found. Raises ValueError
    (:class:`~twm_interface.Refused`, PresetError) or OSError (a preset path that cannot be read)."""
    p = PARAMETERS.defaults() | PARAMETERS.check_all(params)
    physics, publish = p["physics_rate"], p["publish_rate"]
    if physics < publish or not math.isclose(physics / publish, round(physics / publish), abs_tol=1e-9):
        raise Refused("twm_model.publish_rate", publish,
                      f"physics_rate ({physics:g} Hz) must be a whole multiple of publish_rate")
    name = p["preset"]
    if not name.endswith((".yaml", ".yml")) and name not in list_presets():
        raise Refused("twm_model.preset", name, "one of " + ", ".join(list_presets()) + " or a preset YAML path"
                      + did_you_mean(name, list_presets()))
    return p, load_preset(name, p["rotor"] or None)
