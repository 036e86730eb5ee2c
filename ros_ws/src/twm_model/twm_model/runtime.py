"""The model node's logic without ROS: drive commands in, the motor stepped in time, outputs and diagnostics out.

:class:`MotorRuntime` owns a :class:`~twm_model.physics.realtime.transient.MotorSimulator` and does what the
``twm_model`` node does between its messages (docs/DESIGN.md, "Time and lockstep"):

* ``stepping`` (headless lockstep): :meth:`MotorRuntime.command` queues each valid DriveCommand at its stamp;
  :meth:`MotorRuntime.advance` integrates one publish period [t, t + Δ) with the newest command stamped <= t
  (commands apply from their stamp on, never on arrival), so the same inputs give bit-identical outputs;
* ``realtime``: commands apply when taken; :meth:`MotorRuntime.catch_up` integrates up to the node's clock.

In both modes a valid command with ``enable`` false switches the output off at once, and ``command_timeout``
switches it off when no valid command has come for that long. The node converts messages to the SI values
taken and returned here; the in-process engine (``twm_tools.engine``) calls the same methods, so a run gives
the same states on the graph and in one process.
"""

import functools
import math
from dataclasses import dataclass, field

from .physics.drive import Drive
from .physics.realtime import opmap
from .physics.realtime.thermal import load_parameters
from .physics.realtime.transient import Load, MotorSimulator
from .physics.structure.presets import load_preset

KELVIN = 273.15
#: The model's parameters: name -> (default, description). The node declares them; :func:`from_parameters`
#: builds the runtime from them.
PARAMETERS = {
    "preset": ("usr60", "motor preset name or YAML path"),
    "rotor": ("", "rotor key of the preset's array ('' = default)"),
    "ideal_wave": (False, "degenerate, aligned modes (no Δf, Δθ)"),
    "ambient_temperature": (22.0, "ambient [degC]"),
    "cooling": ("natural", "'natural' or 'forced_air'"),
    "cooling_air_temperature": (15.0, "forced-air inlet [degC]"),
    "load_constant_torque": (0.0, "shaft load [N m]"),
    "load_viscous": (0.0, "shaft load [N m s/rad]"),
    "load_stiffness": (0.0, "shaft load [N m/rad]"),
    "load_spring_zero": (0.0, "shaft load [rad]"),
    "load_inertia": (0.0, "shaft load [kg m^2]"),
    "load_use_topic": (False, "add the load_torque topic's torque"),
    "physics_rate": (1000.0, "physics steps per second [Hz]"),
    "publish_rate": (100.0, "output rate [Hz]"),
    "joint_name": ("twm_shaft", "JointState joint name"),
    "command_timeout": (2.0, "drive off after this long without a command [s] (a peer may pause for up to 1 s "
                        "under load); 0 disables"),
    "mode": ("realtime", "'realtime' or 'stepping'"),
    "step_sync": (True, "stepping: wait for a DriveCommand stamped at the current time"),
    "step_sync_timeout": (10.0, "stepping: wall-clock wait [s]"),
    "peer_timeout": (30.0, "stepping with step_sync: wall-clock wait at t = 0 for the commanding peer [s]"),
    "duration": (0.0, "stepping: stop after this long [s]; 0: never"),
}
#: Largest drive amplitude accepted [V peak] (the Shinsei driver's ~150 V_p with margin; Table 5.1 ends at 200).
MAX_AMPLITUDE = 400.0
#: Parameters that may change at run time (the others are read once at start-up).
RUNTIME_PARAMETERS = ("ambient_temperature", "cooling", "cooling_air_temperature", "load_constant_torque",
                      "load_viscous", "load_stiffness", "load_spring_zero", "load_inertia", "load_use_topic",
                      "command_timeout")
#: Parameters refused after start-up.
FIXED_PARAMETERS = ("preset", "rotor", "ideal_wave", "physics_rate", "publish_rate", "mode")
LOAD_PARAMETERS = {"load_constant_torque": "constant", "load_viscous": "viscous", "load_stiffness": "stiffness",
                   "load_spring_zero": "spring_zero", "load_inertia": "inertia", "load_use_topic": "use_external"}
#: Diagnostics levels (diagnostic_msgs/DiagnosticStatus).
OK, WARN = 0, 1
STATUS_TEXT = {"ok": "ok", "stalled": "stalled", "unpowered": "unpowered", "degraded": "degraded (outside the map)",
               "failed": "failed"}


def drive_from_command(enable, amplitude_a, amplitude_b, frequency, phase_b, band):
    """The :class:`Drive` a DriveCommand asks for, or None for output off.

    Amplitudes [V peak], frequency [Hz], phase of B [rad]; ``band`` (low, high) [Hz]: the preset's drive band.
    Raises ValueError naming the bad field.
    """
    fields = {"amplitude_a": amplitude_a, "amplitude_b": amplitude_b, "frequency": frequency, "phase_b": phase_b}
    for name, value in fields.items():
        if not math.isfinite(value):
            raise ValueError(f"{name} is {value}")
    if not enable:
        return None
    for name in ("amplitude_a", "amplitude_b"):
        if not 0.0 <= fields[name] <= MAX_AMPLITUDE:
            raise ValueError(f"{name} = {fields[name]:.6g} V outside [0, {MAX_AMPLITUDE:.0f}] V")
    if not band[0] <= frequency <= band[1]:
        raise ValueError(f"frequency = {frequency:.6g} Hz outside the preset's band [{band[0]:.0f}, {band[1]:.0f}] Hz")
    return Drive(amplitude_a, amplitude_b, frequency, math.remainder(phase_b, 2.0 * math.pi))


def check_parameters(values):
    """Reason a set of run-time parameter values is refused, or None when every value is acceptable."""
    for name, value in values.items():
        if name in FIXED_PARAMETERS:
            return f"{name} is fixed at start-up"
        if name == "cooling":
            if value not in ("natural", "forced_air"):
                return "cooling must be 'natural' or 'forced_air'"
        elif name in RUNTIME_PARAMETERS and name != "load_use_topic" and isinstance(value, int | float):
            if not math.isfinite(value):
                return f"{name} must be finite"
            if name in ("load_viscous", "load_stiffness", "load_inertia", "command_timeout") and value < 0:
                return f"{name} must be >= 0"
    return None


@dataclass
class Diagnostic:
    """One /diagnostics status of the model: ``level`` (:data:`OK`, :data:`WARN`), texts, key → value texts."""

    level: int
    message: str
    hardware_id: str
    values: dict = field(default_factory=dict)
    name: str = "twm_model: motor"


def from_parameters(params, progress=None):
    """A :class:`MotorRuntime` for parameter values ``params`` (missing ones take :data:`PARAMETERS`' defaults).

    Loads the preset and its operating-point map (built on first use, then cached: ``progress(done, total)``
    hears of the build). Raises ValueError (or PresetError) for values that make no motor.
    """
    p = {name: default for name, (default, _) in PARAMETERS.items()} | dict(params)
    unknown = sorted(set(params) - set(PARAMETERS))
    if unknown:
        raise ValueError(f"unknown model parameter(s) {', '.join(unknown)}")
    if p["mode"] not in ("realtime", "stepping"):
        raise ValueError(f"parameter mode must be 'realtime' or 'stepping', got {p['mode']!r}")
    if not (p["physics_rate"] > 0 and p["publish_rate"] > 0 and p["physics_rate"] >= p["publish_rate"]):
        raise ValueError("need physics_rate >= publish_rate > 0")
    reason = check_parameters({k: p[k] for k in RUNTIME_PARAMETERS})
    if reason:
        raise ValueError(reason)
    preset = load_preset(p["preset"], p["rotor"] or None)
    table = _operating_map(p["preset"], preset.rotor.key, p["ideal_wave"], progress)
    sim = MotorSimulator(table, load_parameters(preset), dt=1.0 / p["physics_rate"],
                         ambient=p["ambient_temperature"] + KELVIN, forced_air=p["cooling"] == "forced_air",
                         air_temperature=p["cooling_air_temperature"] + KELVIN)
    runtime = MotorRuntime(sim, steps_per_period=max(1, int(round(p["physics_rate"] / p["publish_rate"]))),
                           mode=p["mode"], band=preset.drive_band, command_timeout=p["command_timeout"], preset=preset)
    runtime.set_load(**{field: p[name] for name, field in LOAD_PARAMETERS.items()})
    return runtime


@functools.lru_cache(maxsize=8)
def _operating_map(preset, rotor, ideal, progress):
    """The operating-point map (:func:`opmap.load_or_build`), read once per process (it is not modified)."""
    return opmap.load_or_build(preset, rotor, ideal=ideal, progress=progress)


class MotorRuntime:
    """The model node's time loop and command handling (module docstring).

    Parameters
    ----------
    sim : MotorSimulator
    steps_per_period : int
        Physics steps per publish period.
    mode : {"stepping", "realtime"}
    band : (float, float)
        Drive band of the preset [Hz]; commands outside are rejected.
    command_timeout : float
        Output off after this long without a valid DriveCommand [s]; 0 disables.
    preset : Preset, optional
        The motor's preset (named in the diagnostics).
    """

    def __init__(self, sim, *, steps_per_period, mode, band, command_timeout, preset=None):
        if mode not in ("stepping", "realtime"):
            raise ValueError(f"mode must be 'stepping' or 'realtime', got {mode!r}")
        self.sim = sim
        self.steps_per_period = int(steps_per_period)
        self.period_ns = int(round(self.steps_per_period * sim.dt * 1e9))
        self.mode = mode
        self.band = tuple(band)
        self.command_timeout = float(command_timeout)
        self.preset = preset
        self.label = f"{preset.name} rotor {preset.rotor.key}" if preset else ""
        self.hardware_id = preset.name if preset else ""
        self.counters = {"commands": 0, "rejected": 0, "timeouts": 0, "sync_timeouts": 0}
        self.last_rejection = ""
        self.timed_out = False
        self.pending = []  # stepping: (stamp ns, Drive or None), in arrival order
        self.latest_stamp_ns = -1  # stepping: the newest stamp of any command, valid or not (answers the lockstep)
        self.last_command_ns = None  # the stamp (stepping) or arrival time (real time) of the last valid command
        self.next_diagnostic_ns = 0
        self.clock_ns = None  # real time: the time the physics has reached

    # ---- inputs ---------------------------------------------------------------------------------------
    def command(self, stamp_ns, now_ns, enable, amplitude_a, amplitude_b, frequency, phase_b):
        """A DriveCommand stamped ``stamp_ns`` taken at ``now_ns`` (the node's clock); the fields in SI.

        Returns the reason it was rejected (the previous drive is kept), or None.
        """
        try:
            drive = drive_from_command(enable, amplitude_a, amplitude_b, frequency, phase_b, self.band)
        except ValueError as exc:
            self.counters["rejected"] += 1
            self.last_rejection = str(exc)
            if self.mode == "stepping":  # a rejected command still answers the lockstep for its time
                self.latest_stamp_ns = max(self.latest_stamp_ns, stamp_ns)
            return self.last_rejection
        self.counters["commands"] += 1
        if self.mode == "stepping":
            self.pending.append((stamp_ns, drive))
            self.latest_stamp_ns = max(self.latest_stamp_ns, stamp_ns)
        else:
            self._apply(drive, now_ns)
        return None

    def load_torque(self, value):
        """An external load torque [N m] (used while the load's ``use_external`` is on); returns a rejection
        reason or None."""
        if not math.isfinite(value):
            self.counters["rejected"] += 1
            self.last_rejection = f"load_torque is {value}"
            return self.last_rejection
        self.sim.load.external = float(value)
        return None

    def set_load(self, **fields):
        """SetLoad: a new :class:`Load` from ``fields`` (constant, viscous, stiffness, spring_zero, use_external,
        inertia), keeping the external torque received. Raises ValueError for a bad value."""
        self.sim.set_load(Load(external=self.sim.load.external, **fields))

    def set_parameters(self, values, current):
        """Apply run-time parameter ``values`` (already checked, :func:`check_parameters`); ``current``: every
        parameter's present value (the load is rebuilt from it)."""
        self.sim.set_thermal_boundary(
            ambient=values["ambient_temperature"] + KELVIN if "ambient_temperature" in values else None,
            forced_air=(values["cooling"] == "forced_air") if "cooling" in values else None,
            air_temperature=values["cooling_air_temperature"] + KELVIN if "cooling_air_temperature" in values else None)
        if "command_timeout" in values:
            self.command_timeout = float(values["command_timeout"])
        if any(k in LOAD_PARAMETERS for k in values):
            merged = {**{k: current[k] for k in LOAD_PARAMETERS}, **{k: v for k, v in values.items() if k in LOAD_PARAMETERS}}
            self.set_load(**{LOAD_PARAMETERS[k]: (bool(v) if k == "load_use_topic" else float(v))
                             for k, v in merged.items()})

    def reset(self, keep_position=False):
        """Rotor at rest, temperatures at ambient (Reset.srv)."""
        self.sim.reset(keep_position=keep_position)

    # ---- time -------------------------------------------------------------------------------------------
    def advance(self, t_ns):
        """Stepping: integrate [t, t + Δ) with the newest command stamped <= ``t_ns``; returns True when the
        command timeout switched the output off."""
        due = [c for c in self.pending if c[0] <= t_ns]
        if due:
            self.pending = [c for c in self.pending if c[0] > t_ns]
            stamp, drive = max(reversed(due), key=lambda c: c[0])  # the newest stamp; of equal ones the last
            self._apply(drive, stamp)
        timed_out = self._check_timeout(t_ns)
        self.sim.step(self.steps_per_period)
        return timed_out

    def catch_up(self, now_ns):
        """Real time: integrate from where the physics is to ``now_ns`` (at most ten periods after a stall of
        the process, so that it does not run away); returns (stepped, timed out)."""
        if self.clock_ns is None:
            self.clock_ns = now_ns
        n = int(round((now_ns - self.clock_ns) * 1e-9 / self.sim.dt))
        if n <= 0:
            return False, False
        self.clock_ns += int(n * self.sim.dt * 1e9)
        timed_out = self._check_timeout(now_ns)
        self.sim.step(min(n, 10 * self.steps_per_period))
        return True, timed_out

    def _apply(self, drive, stamp_ns):
        self.sim.set_drive(drive)
        self.last_command_ns = stamp_ns
        self.timed_out = False

    def _check_timeout(self, now_ns):
        if (self.command_timeout > 0 and self.last_command_ns is not None and self.sim.drive is not None
                and (now_ns - self.last_command_ns) * 1e-9 > self.command_timeout):
            self.sim.set_drive(None)
            self.timed_out = True
            self.counters["timeouts"] += 1
            return True
        return False

    # ---- diagnostics ------------------------------------------------------------------------------------
    def diagnostic(self, force=False):
        """The model's diagnostics status now; ``force``: an event (a rejection) is reported with it."""
        status = self.sim.snapshot().status
        level, message = OK, STATUS_TEXT[status]
        if status in ("degraded", "stalled") or self.timed_out:
            level = WARN
        if self.timed_out:
            message += "; drive command timed out, drive off"
        if force and self.last_rejection:
            level = WARN
            message += f"; last command rejected: {self.last_rejection}"
        values = {
            "preset": self.label, "mode": self.mode, "commands": self.counters["commands"],
            "rejected_commands": self.counters["rejected"], "last_rejection": self.last_rejection,
            "timeouts": self.counters["timeouts"], "step_sync_timeouts": self.counters["sync_timeouts"],
            "stator_temperature_degC": f"{self.sim.thermal.temperatures[0] - KELVIN:.2f}",
        }
        return Diagnostic(level, message, self.hardware_id, {k: str(v) for k, v in values.items()})

    def due_diagnostic(self, ns):
        """The periodic (1 Hz) diagnostics status when one is due at ``ns``, else None."""
        if ns < self.next_diagnostic_ns:
            return None
        self.next_diagnostic_ns = ns + 1_000_000_000
        return self.diagnostic()

    def event_diagnostic(self, ns, force=False):
        """A diagnostics status for an event at ``ns`` (it also restarts the 1 Hz cadence)."""
        self.next_diagnostic_ns = ns + 1_000_000_000
        return self.diagnostic(force=force)
