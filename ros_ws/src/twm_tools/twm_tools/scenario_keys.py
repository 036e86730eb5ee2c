"""The keys of a scenario file, declared (kind, unit, allowed range, meaning), for the parser and the docs.

Most are the nodes' own declarations under the scenario's names (``speed`` is DriverCommand's setpoint with
its sign as the direction, ``ambient`` the model's ``ambient_temperature``, ``load`` SetLoad's request), so
a scenario accepts exactly what the nodes accept (a step's key has no default: a key not given changes
nothing). Times are bounded by :data:`MAX_DURATION`. docs/DESIGN.md's table of them is printed from here
(:mod:`twm_tools.interface_tables`).
"""

from dataclasses import replace

from twm_driver_emu.driver.constants import Injection, SpeedMode, TrackingMode
from twm_driver_emu.interface import DRIVER_COMMAND, MAX_SPEED_SETPOINT
from twm_interface import Field, Interface
from twm_model.interface import LOAD_TORQUE, MAX_DURATION
from twm_model.interface import PARAMETERS as MODEL_PARAMETERS

SCHEMA = "twm-scenario/1"
#: The largest file a scenario may be [bytes].
MAX_FILE_BYTES = 1 << 20
TRACKING = {mode.name.lower(): int(mode) for mode in TrackingMode}
SPEED_MODES = {mode.name.lower(): int(mode) for mode in SpeedMode}
FAULTS = {fault.name.lower(): int(fault) for fault in Injection}
#: Model parameters the runner sets (the run's mode and length).
RUNNER_PARAMETERS = ("mode", "duration", "step_sync")

TOP = Interface("scenario", [
    Field("schema", "str", choices=(SCHEMA,), text="the format"),
    Field("name", "str", text="a word: run directories are named after it"),
    Field("description", "str", default="", text="what the scenario shows"),
    Field("duration", "float", "s", 0.0, MAX_DURATION, low_open=True,
          text="motor time of the run; default: where the last step ends"),
    Field("model", "map", default={}, text="model parameters at start (twm_model's, but mode, duration, step_sync)"),
    Field("driver", "map", default={}, text="driver parameters at start (twm_driver's and its section.key "
          "settings); the preset defaults to the model's"),
    Field("steps", "list", text="the steps, in order (numbered from 0 in messages)"),
], "a scenario file's top level")

STEP = Interface("step", [
    Field("at", "float", "s", 0.0, MAX_DURATION, text="absolute scenario time of the step (not before the current)"),
    replace(DRIVER_COMMAND["enable"], text="DriverCommand.enable"),
    replace(DRIVER_COMMAND["direction"], choices=(-1, 1), text="DriverCommand.direction"),
    Field("speed", "float", "rad/s", -MAX_SPEED_SETPOINT, MAX_SPEED_SETPOINT,
          text="DriverCommand.speed_setpoint; a negative value also sets direction -1"),
    Field("tracking", "str", choices=tuple(TRACKING), text="DriverCommand.tracking_mode"),
    Field("speed_mode", "str", choices=tuple(SPEED_MODES), text="DriverCommand.speed_mode"),
    replace(DRIVER_COMMAND["fixed_frequency"], text="DriverCommand.fixed_frequency, in the driver preset's band"),
    Field("load", "map", text="SetLoad: constant_torque, viscous, stiffness, spring_zero, use_topic, inertia (the "
          "fields not given keep their value)"),
    replace(LOAD_TORQUE["data"], name="load_torque", text="published on /twm/load_torque (used when "
            "load.use_topic is true)"),
    replace(MODEL_PARAMETERS["ambient_temperature"], name="ambient", default=None,
            text="model parameter ambient_temperature"),
    replace(MODEL_PARAMETERS["cooling"], default=None, text="model parameter cooling"),
    replace(MODEL_PARAMETERS["cooling_air_temperature"], name="cooling_air", default=None,
            text="model parameter cooling_air_temperature"),
    Field("fault", "map", text="InjectFault: {inject: NAME, magnitude: x} or {clear: NAME}; NAME one of "
          + ", ".join(FAULTS)),
    Field("reset", "map", text="Reset: true or {keep_position: bool}"),
    Field("model_params", "map", text="other model parameters (after t = 0 only the run-time ones)"),
    Field("driver_params", "map", text="driver parameters and settings (after t = 0 not the read-only ones)"),
    Field("note", "str", text="text written to the run's event log"),
    Field("wait", "float", "s", 0.0, MAX_DURATION, text="advance the scenario time by this much after the step"),
], "one step of a scenario; its keys apply at the step's time, in this order")

FAULT = Interface("fault", [
    Field("inject", "str", choices=tuple(FAULTS), text="the fault to inject"),
    Field("magnitude", "float", default=0.0, text="its magnitude (InjectFault)"),
    Field("clear", "str", choices=tuple(FAULTS), text="the fault to clear"),
], "a step's fault")
RESET = Interface("reset", [Field("keep_position", "bool", default=False, text="Reset.keep_position")],
                  "a step's reset")
