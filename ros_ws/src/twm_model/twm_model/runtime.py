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

import dataclasses
import math
from dataclasses import dataclass, field

from twm_interface import InputCounts, Refused

from . import interface
from .interface import (
    DRIVE_COMMAND,
    ENVELOPE,
    LOAD_PARAMETERS,
    LOAD_TORQUE,
    MAX_STAMP_AHEAD,
    SET_LOAD,
    check_parameters,
    start_parameters,
)
from .physics.drive import Drive
from .physics.realtime import opmap
from .physics.realtime.thermal import load_parameters
from .physics.realtime.transient import Load, MotorSimulator

KELVIN = 273.15
#: The model's parameters, name -> (default, description), for declaring them (the declarations with unit and
#: range: :data:`twm_model.interface.PARAMETERS`).
PARAMETERS = {f.name: (f.default, f.text) for f in interface.PARAMETERS}
#: The inputs counted (:attr:`MotorRuntime.inputs`).
INPUTS = ("drive_command", "load_torque", "set_load", "parameters")
#: Diagnostics levels (diagnostic_msgs/DiagnosticStatus).
OK, WARN, ERROR = 0, 1, 2
STATUS_TEXT = {"ok": "ok", "stalled": "stalled", "unpowered": "unpowered", "degraded": "degraded (outside the map)",
               "failed": "failed"}
_HARMONICS = ("harmonic_orders", "harmonic_amplitude_a", "harmonic_phase_a", "harmonic_amplitude_b",
              "harmonic_phase_b")


def drive_from_command(enable, amplitude_a, amplitude_b, frequency, phase_b, band, harmonics=None):
    """The :class:`Drive` a DriveCommand asks for, or None for output off.

    Amplitudes [V peak], frequency [Hz], phase of B [rad]; ``band`` (low, high) [Hz]: the preset's drive band;
    ``harmonics``: the message's harmonic lists by field name (checked, not used: the model drives the
    fundamental). Raises :class:`~twm_interface.Refused` naming the field, value and allowed range
    (:data:`twm_model.interface.DRIVE_COMMAND`).
    """
    fields = {"amplitude_a": amplitude_a, "amplitude_b": amplitude_b, "frequency": frequency, "phase_b": phase_b}
    if not enable:
        for name, value in fields.items():
            if not math.isfinite(value):
                raise Refused(DRIVE_COMMAND.qualified(name), value, "must be finite")
        return None
    check = DRIVE_COMMAND.check
    check("amplitude_a", amplitude_a)
    check("amplitude_b", amplitude_b)
    DRIVE_COMMAND["frequency"].within(*band).check(frequency, DRIVE_COMMAND.qualified("frequency"))
    check("phase_b", phase_b)
    if harmonics:
        lists = {name: check(name, list(harmonics.get(name, ()))) for name in _HARMONICS}
        orders = lists["harmonic_orders"]
        if any(n % 2 == 0 for n in orders):
            raise Refused(DRIVE_COMMAND.qualified("harmonic_orders"), list(orders), "orders must be odd")
        for name in _HARMONICS[1:]:
            if len(lists[name]) != len(orders):
                raise Refused(DRIVE_COMMAND.qualified(name), list(lists[name]),
                              f"needs one entry per harmonic order ({len(orders)})")
    return Drive(amplitude_a, amplitude_b, frequency, phase_b)


def outside_envelope(snapshot):
    """Why a motor state is outside :data:`twm_model.interface.ENVELOPE` (or not finite), or None."""
    lo, hi, unit = ENVELOPE["speed"]
    if not lo <= snapshot.speed <= hi:
        return f"rotor speed {snapshot.speed:.4g} {unit} outside the model's envelope [{lo:g}, {hi:g}] {unit}"
    lo, hi, unit = ENVELOPE["temperature"]
    for name in ("stator", "rotor", "housing"):
        celsius = getattr(snapshot, f"{name}_temperature") - KELVIN
        if not lo <= celsius <= hi:
            return f"{name} temperature {celsius:.4g} {unit} outside the model's envelope [{lo:g}, {hi:g}] {unit}"
    for name in ("position", "load_torque", "interface_torque", "input_power", "output_power"):
        if not math.isfinite(getattr(snapshot, name)):
            return f"{name} is {getattr(snapshot, name)}"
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
    """A :class:`MotorRuntime` for start parameters ``params`` (checked by :func:`start_parameters`).

    Loads the preset's operating-point map (built on first use, then cached: ``progress(done, total)`` hears
    of the build).
    """
    p, preset = start_parameters(params)
    table = _operating_map(p["preset"], preset.rotor.key, p["ideal_wave"], progress)
    steps = round(p["physics_rate"] / p["publish_rate"])
    sim = MotorSimulator(table, load_parameters(preset), dt=1.0 / p["physics_rate"],
                         ambient=p["ambient_temperature"] + KELVIN, forced_air=p["cooling"] == "forced_air",
                         air_temperature=p["cooling_air_temperature"] + KELVIN)
    runtime = MotorRuntime(sim, steps_per_period=steps, mode=p["mode"], band=preset.drive_band,
                           command_timeout=p["command_timeout"], preset=preset)
    runtime._set_load({name: p[param] for param, name in LOAD_PARAMETERS.items()})
    return runtime


_MAPS = {}  # (preset, rotor, ideal) -> OperatingMap read in this process


def _operating_map(preset, rotor, ideal, progress):
    """The operating-point map (:func:`opmap.load_or_build`), read once per process (it is not modified);
    ``progress`` hears of a build, and is not part of what the map is."""
    key = (preset, rotor, ideal)
    if key not in _MAPS:
        _MAPS[key] = opmap.load_or_build(preset, rotor, ideal=ideal, progress=progress)
    return _MAPS[key]


class MotorRuntime:
    """The model node's time loop and command handling (module docstring).

    Parameters
    ----------
    sim : MotorSimulator
    steps_per_period : int
        Physics steps per publish period.
    mode : {"stepping", "realtime"}
    band : (float, float)
        Drive band of the preset [Hz]; commands outside are refused.
    command_timeout : float
        Output off after this long without a valid DriveCommand [s]; 0 disables.
    preset : Preset, optional
        The motor's preset (named in the diagnostics).

    Attributes
    ----------
    inputs : InputCounts
        What each input (:data:`INPUTS`) brought: taken, refused, lost; the last refusal.
    failed : str
        Why the motor's state left :data:`~twm_model.interface.ENVELOPE` ("" while it is inside): the model
        then holds its last good state, reports ``failed`` and integrates no more until :meth:`reset`.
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
        self.inputs = InputCounts(INPUTS)
        self.counters = {"timeouts": 0, "sync_timeouts": 0}
        self.timed_out = False
        self.failed = ""
        self.pending = []  # stepping: (stamp ns, Drive or None), in arrival order
        self.latest_stamp_ns = -1  # stepping: the newest stamp of any command, valid or not (answers the lockstep)
        self.time_ns = 0  # stepping: the time the model has reached (it integrates from here next)
        self.last_command_ns = None  # the stamp (stepping) or arrival time (real time) of the last valid command
        self.next_diagnostic_ns = 0
        self.clock_ns = None  # real time: the time the physics has reached
        self._snapshot = None  # the snapshot of the present state, until an input changes it
        self._good = None  # the last snapshot inside the envelope (held, status failed, while failed)

    # ---- inputs ---------------------------------------------------------------------------------------
    def command(self, stamp_ns, now_ns, enable, amplitude_a, amplitude_b, frequency, phase_b, harmonics=None):
        """A DriveCommand stamped ``stamp_ns`` taken at ``now_ns`` (the node's clock); the fields in SI
        (``harmonics``: the harmonic lists by field name, checked only).

        Returns the refusal text (the previous drive is kept), or None. In stepping a command stamped more
        than :data:`~twm_model.interface.MAX_STAMP_AHEAD` after the model's time is refused and does not answer
        the lockstep; a command refused for its fields still answers it for its time. In stepping a repeat of
        the last command (a peer's answer to outputs published again) is dropped (:mod:`twm_interface.counts`).
        """
        if self.mode == "stepping" and self.inputs.repeat(
                "drive_command", stamp_ns, (enable, amplitude_a, amplitude_b, frequency, phase_b, harmonics)):
            return None
        if self.mode == "stepping" and stamp_ns > self.time_ns + MAX_STAMP_AHEAD * 1e9:
            return self.inputs.refuse("drive_command", Refused(
                DRIVE_COMMAND.qualified("header.stamp"), stamp_ns * 1e-9,
                f"more than {MAX_STAMP_AHEAD:g} s ahead of the model's time {self.time_ns * 1e-9:.6g} s"))
        try:
            drive = drive_from_command(enable, amplitude_a, amplitude_b, frequency, phase_b, self.band, harmonics)
        except Refused as exc:
            if self.mode == "stepping":
                self.latest_stamp_ns = max(self.latest_stamp_ns, stamp_ns)
            return self.inputs.refuse("drive_command", exc)
        self.inputs.take("drive_command")
        if self.mode == "stepping":
            self.pending.append((stamp_ns, drive))
            self.latest_stamp_ns = max(self.latest_stamp_ns, stamp_ns)
        else:
            self._apply(drive, now_ns)
        return None

    def load_torque(self, value):
        """An external load torque [N m] (used while the load's ``use_external`` is on); returns the refusal
        text or None (:data:`~twm_model.interface.LOAD_TORQUE`)."""
        try:
            value = LOAD_TORQUE.check("data", value)
        except Refused as exc:
            return self.inputs.refuse("load_torque", exc)
        self.inputs.take("load_torque")
        self.sim.load.external = value
        self._snapshot = None
        return None

    def set_load(self, **fields):
        """SetLoad with its request fields (:data:`~twm_model.interface.SET_LOAD`: constant_torque, viscous,
        stiffness, spring_zero, use_topic, inertia; those not given take their defaults), keeping the external
        torque received. Raises :class:`~twm_interface.Refused` naming a bad field (the load is kept)."""
        try:
            self.set_period_load(**fields)
        except Refused as exc:
            self.inputs.refuse("set_load", exc)
            raise
        self.inputs.take("set_load")

    def set_period_load(self, **fields):
        """A load computed for the period ahead by whoever composes the motor (a robot arm's, on top of the
        SetLoad load), checked as SetLoad's fields but no SetLoad request: not counted as one. Raises
        :class:`~twm_interface.Refused` (the load is kept)."""
        self._set_load(SET_LOAD.defaults() | SET_LOAD.check_all(fields))

    def _set_load(self, r):
        self.sim.set_load(Load(constant=r["constant_torque"], viscous=r["viscous"], stiffness=r["stiffness"],
                               spring_zero=r["spring_zero"], use_external=r["use_topic"], inertia=r["inertia"],
                               external=self.sim.load.external))
        self._snapshot = None

    def check_parameters(self, values):
        """:func:`check_parameters`, counting a refusal; returns its text or None."""
        reason = check_parameters(values)
        if reason:
            self.inputs.refuse("parameters", reason)
        return reason

    def set_parameters(self, values, current):
        """Apply run-time parameter ``values`` (already checked, :meth:`check_parameters`); ``current``: every
        parameter's present value (the load is rebuilt from it)."""
        self.inputs.take("parameters")
        self.sim.set_thermal_boundary(
            ambient=values["ambient_temperature"] + KELVIN if "ambient_temperature" in values else None,
            forced_air=(values["cooling"] == "forced_air") if "cooling" in values else None,
            air_temperature=values["cooling_air_temperature"] + KELVIN if "cooling_air_temperature" in values else None)
        if "command_timeout" in values:
            self.command_timeout = float(values["command_timeout"])
        if any(k in LOAD_PARAMETERS for k in values):
            merged = {k: current[k] for k in LOAD_PARAMETERS} | {k: v for k, v in values.items() if k in LOAD_PARAMETERS}
            self._set_load({LOAD_PARAMETERS[k]: v for k, v in merged.items()})
        self._snapshot = None

    def reset(self, keep_position=False):
        """Rotor at rest, temperatures at ambient (Reset.srv); a failed model runs again."""
        self.sim.reset(keep_position=keep_position)
        self.failed = ""
        self._snapshot = self._good = None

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
        self._step(self.steps_per_period)
        self.time_ns = t_ns + self.period_ns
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
        self._step(min(n, 10 * self.steps_per_period))
        return True, timed_out

    def snapshot(self):
        """The motor now (a :class:`~twm_model.physics.realtime.snapshot.MotorSnapshot`); while :attr:`failed`
        the last good state, with status ``failed``."""
        if self.failed:
            return self._good
        if self._snapshot is None:
            self._snapshot = self.sim.snapshot()
        return self._snapshot

    def _step(self, n):
        """``n`` physics steps, unless failed; a state outside the envelope fails the model (:attr:`failed`)."""
        if self.failed:
            return
        if self._good is None:
            self._good = self.snapshot()
        self.sim.step(n)
        snapshot = self.sim.snapshot()
        reason = outside_envelope(snapshot)
        if reason:
            self.failed = reason
            snapshot = dataclasses.replace(self._good, status="failed")
        self._snapshot = self._good = snapshot

    def _apply(self, drive, stamp_ns):
        self.sim.set_drive(drive)
        self.last_command_ns = stamp_ns
        self.timed_out = False
        self._snapshot = None

    def _check_timeout(self, now_ns):
        if (self.command_timeout > 0 and self.last_command_ns is not None and self.sim.drive is not None
                and (now_ns - self.last_command_ns) * 1e-9 > self.command_timeout):
            self.sim.set_drive(None)
            self._snapshot = None
            self.timed_out = True
            self.counters["timeouts"] += 1
            return True
        return False

    # ---- diagnostics ------------------------------------------------------------------------------------
    def diagnostic(self, force=False):
        """The model's diagnostics status now; ``force``: an event (a refusal) is reported with it."""
        status = self.snapshot().status
        level, message = OK, STATUS_TEXT[status]
        if status in ("degraded", "stalled") or self.timed_out:
            level = WARN
        if self.timed_out:
            message += "; drive command timed out, drive off"
        if force and self.inputs.last:
            level = WARN
            message += f"; last input refused: {self.inputs.last}"
        if self.failed:
            level = ERROR
            message = f"failed: {self.failed}; state held, Reset to restart"
        values = {
            "preset": self.label, "mode": self.mode, **self.inputs.values(),
            "timeouts": self.counters["timeouts"], "step_sync_timeouts": self.counters["sync_timeouts"],
            "stator_temperature_degC": f"{self.snapshot().stator_temperature - KELVIN:.2f}",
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
