"""The driver node's logic without ROS: when each control update runs, and what it publishes.

:class:`DriverRuntime` takes the node's inputs in SI units (DriverCommands, ElectricalFeedback samples,
encoder and temperature samples, fault injections, parameter changes) and returns what to publish as
:class:`Update` records. It

* runs one control update of :class:`~twm_driver_emu.driver.Driver` per feedback sample, when the
  :class:`~twm_driver_emu.lockstep.LockstepGate` lets it (docs/DESIGN.md, "Time and lockstep"), with the
  encoder and temperature samples stamped at or before the sample's stamp;
* answers a sample with the stamp already answered (a stepping model publishes its outputs again while it
  waits) with the update already computed, and never runs a step twice;
* decides when a diagnostics record is due: on a change of state, fault flags, level or notes, and every
  ``diagnostics_period`` of feedback time;
* turns the output off and reports a FAULT when the caller's watchdog finds the feedback lost.

The rclpy node (:mod:`twm_driver_emu.node`) converts messages to and from these values and keeps the
wall-clock and node-clock watchdogs; an in-process engine calls it directly. Identical input sequences give
identical outputs.
"""

import dataclasses
import math
from dataclasses import dataclass

from twm_driver_emu import interface
from twm_driver_emu.driver import Applied, Driver, Status, load_config
from twm_driver_emu.driver.settings import SETTINGS
from twm_driver_emu.interface import (
    DRIVER_COMMAND,
    ELECTRICAL_FEEDBACK,
    FAULT_MAGNITUDE,
    INJECT_FAULT,
    JOINT_STATE,
    MAX_STAMP_AHEAD,
    READ_ONLY,
    TEMPERATURE,
)
from twm_driver_emu.lockstep import LockstepGate
from twm_interface import InputCounts, Refused, unknown_name

#: The auxiliary inputs, by the names the lockstep gate and ``feedback(expect_aux=...)`` use.
AUX_INPUTS = ("encoder", "temperature")
#: The driver node's own parameters, name -> (default, description, read only), for declaring them (the
#: declarations with unit and range: :data:`twm_driver_emu.interface.NODE_PARAMETERS`). The settings of its
#: configuration file are parameters too, named ``section.key`` (:meth:`DriverConfig.flat`).
NODE_PARAMETERS = {f.name: (f.default, f.text, f.name in READ_ONLY) for f in interface.NODE_PARAMETERS}
#: The inputs counted (:attr:`DriverRuntime.inputs`).
INPUTS = ("driver_command", "electrical_feedback", "temperature", "joint_states", "inject_fault", "parameters")
_FEEDBACK_FIELDS = tuple(f.name for f in ELECTRICAL_FEEDBACK)


def stamp_seconds(sec, nanosec):
    """A header stamp in seconds, as the driver reads every stamp (``sec + 1e-9 nanosec``)."""
    return sec + 1e-9 * nanosec


def _split(values):
    """(node parameters, settings) of ``values``; a name that is neither is refused, with the nearest one."""
    declared, node, settings = interface.NODE_PARAMETERS, {}, {}
    for name, value in values.items():
        if name in declared:
            node[name] = declared.check(name, value)
        elif name in SETTINGS:
            settings[name] = value
        elif name != "use_sim_time":
            raise Refused(f"{declared.name} parameter {name}",
                          reason=unknown_name(name, [f.name for f in declared] + [f.name for f in SETTINGS]))
    return node, settings


def node_parameters(params):
    """(node parameters with their defaults, the configuration they and the ``section.key`` settings in
    ``params`` select). Every value is checked against its declaration; raises ValueError
    (:class:`~twm_interface.Refused`) naming a bad name or value, with the nearest known name."""
    node, settings = _split(params)
    node = interface.NODE_PARAMETERS.defaults() | node
    return node, load_config(node["preset"], node["rotor"]).with_overrides(settings)


def check_parameters(values, config):
    """The reason a run-time change of parameters ``values`` (node parameters and ``section.key`` settings)
    is refused under the present ``config`` (field, value and allowed range, or why it cannot change), or
    None."""
    try:
        node, settings = _split(values)
        if settings:
            config.with_overrides(settings)
    except Refused as exc:
        return str(exc)
    fixed = [name for name in node if name in READ_ONLY]
    return f"{fixed[0]} is read-only" if fixed else None


@dataclass(frozen=True)
class Update:
    """One control update's result, to publish."""

    t: float  # the feedback stamp it answers [s] (DriveCommand and DriverStatus are stamped with it)
    applied: Applied  # the DriveCommand content
    status: Status  # the DriverStatus content
    diagnostics: bool  # True when a /diagnostics record of this status is due now
    repeat: bool = False  # True when this re-sends an update already computed (model re-published step t)


class DriverRuntime:
    """The driver node's logic: inputs in, updates to publish out.

    Parameters
    ----------
    config : DriverConfig
        A validated configuration.
    encoder : bool
        Use the encoder input (closed speed loops, encoder stall detection).
    command_timeout : float
        Output off (TIMEOUT) without a command this recent [s]; 0: no watchdog.
    seed : int
        Seed of the injected sensor noise.
    sync : bool
        Lockstep: each update waits for its command and for the auxiliary inputs in step with the feedback.
    diagnostics_period : float
        Feedback time between diagnostics records of an unchanged status [s]; 0: on changes only.

    Attributes
    ----------
    driver : Driver
        The logic (for reading: its state and configuration).
    gate : LockstepGate
        When updates run (for reading: ``pending``, ``waiting_for()``, ``last_t``).
    lost : bool
        The feedback was reported lost (:meth:`feedback_lost`) and no update has run since.
    inputs : InputCounts
        What each input (:data:`INPUTS`) brought: taken, refused, lost; the refusals to report
        (:meth:`refusal_diagnostics`).
    """

    def __init__(self, config, *, encoder=False, command_timeout=0.5, seed=0, sync=False, diagnostics_period=1.0):
        self.driver = Driver(config, encoder=encoder, command_timeout=command_timeout, seed=seed)
        self.gate = LockstepGate(sync, aux_names=AUX_INPUTS)
        self.diagnostics_period = float(diagnostics_period)
        self.lost = False
        self.inputs = InputCounts(INPUTS)
        self.latest_feedback_t = None  # the newest feedback stamp received [s]
        self._encoder_samples = []  # (t [s], position [rad]) not yet given to the driver
        self._temperature_samples = []  # (t [s], degC)
        self._last = None  # the Update of the last feedback sample processed
        self._last_diagnostics = None  # (what a change is judged by, status t [s]) of the last record

    # -- inputs: each returns the updates it made due, oldest first -------------------------------------------

    def command(self, cmd, now=None):
        """A DriverCommand (``cmd.t``: its stamp, or its arrival time when unstamped [s]); ``now``: the
        driver's clock [s] (None: the newest feedback stamp is the driver's time).

        Its fields are checked (:data:`~twm_driver_emu.interface.DRIVER_COMMAND`; the fixed frequency against
        the settings' band): a refused command is counted and reported, and the last good one stays in force;
        it still answers the lockstep for its stamp. A command stamped more than
        :data:`~twm_driver_emu.interface.MAX_STAMP_AHEAD` after the driver's time is refused and answers
        nothing; the command watchdog counts from the stamp, or from the driver's time if that is earlier,
        so no stamp holds it off.
        """
        known = max((x for x in (now, self.latest_feedback_t) if x is not None), default=None)
        if known is not None and cmd.t > known + MAX_STAMP_AHEAD:
            self.inputs.refuse("driver_command", Refused(
                DRIVER_COMMAND.qualified("header.stamp"), cmd.t,
                f"more than {MAX_STAMP_AHEAD:g} s ahead of the driver's time {known:.6g} s"))
            return []
        try:
            self._check_command(cmd)
        except Refused as exc:
            self.inputs.refuse("driver_command", exc)
        else:
            self.inputs.take("driver_command")
            self.driver.command(cmd if known is None or cmd.t <= known else dataclasses.replace(cmd, t=known))
        return self._run(self.gate.offer_command(cmd.t))

    def _check_command(self, cmd):
        check = DRIVER_COMMAND.check
        check("enable", cmd.enable)
        check("direction", cmd.direction)
        check("speed_setpoint", cmd.speed_setpoint)
        check("tracking_mode", cmd.tracking_mode)
        check("speed_mode", cmd.speed_mode)
        DRIVER_COMMAND["fixed_frequency"].within(*self.driver.cfg.frequency.band_hz).check(
            cmd.fixed_frequency, DRIVER_COMMAND.qualified("fixed_frequency"))

    def encoder(self, t, position):
        """An encoder sample: shaft position [rad] at ``t`` [s]; ignored while the encoder is off; a position
        outside :data:`~twm_driver_emu.interface.JOINT_STATE`'s range is refused."""
        if not self.driver.encoder_enabled or self.inputs.repeat("joint_states", t, position):
            return []
        try:
            position = JOINT_STATE.check("position", position)
        except Refused as exc:
            self.inputs.refuse("joint_states", exc)
            return []
        self.inputs.take("joint_states")
        self._encoder_samples.append((t, position))
        return self._run(self.gate.offer_aux("encoder", t))

    def temperature(self, t, celsius):
        """A sample of the motor's temperature sensor [degC] at ``t`` [s] (checked as
        :data:`~twm_driver_emu.interface.TEMPERATURE`); a repeat of the last sample is dropped."""
        if self.inputs.repeat("temperature", t, celsius):
            return []
        try:
            celsius = TEMPERATURE.check("temperature", celsius)
        except Refused as exc:
            self.inputs.refuse("temperature", exc)
            return []
        self.inputs.take("temperature")
        self._temperature_samples.append((t, celsius))
        return self._run(self.gate.offer_aux("temperature", t))

    def feedback(self, fb, expect_aux=()):
        """An ElectricalFeedback sample (:class:`~twm_driver_emu.driver.Feedback`, ``fb.t`` its stamp [s]).

        ``expect_aux``: before the first update, the auxiliary inputs (:data:`AUX_INPUTS`) that will deliver a
        sample stamped like it (their publishers are on the graph), which the first update then waits for in
        lockstep; later updates learn that from the stamps. A sample with the stamp last answered is answered
        again (``repeat``), and a repeat of the last sample (the model published the step again) is not
        counted (:mod:`twm_interface.counts`); an older one is ignored. A sample whose fields are outside
        :data:`~twm_driver_emu.interface.ELECTRICAL_FEEDBACK` is refused (counted, reported, no update).
        """
        last = self._last
        if self.inputs.repeat("electrical_feedback", fb.t, fb):
            return [dataclasses.replace(last, diagnostics=False, repeat=True)] if last and fb.t == last.t else []
        try:
            for name in _FEEDBACK_FIELDS:
                ELECTRICAL_FEEDBACK.check(name, getattr(fb, name))
        except Refused as exc:
            self.inputs.refuse("electrical_feedback", exc)
            return []
        self.inputs.take("electrical_feedback")
        self.latest_feedback_t = fb.t if self.latest_feedback_t is None else max(self.latest_feedback_t, fb.t)
        if last is not None and fb.t <= last.t:
            return [dataclasses.replace(last, diagnostics=False, repeat=True)] if fb.t == last.t else []
        if self.gate.last_t is None:
            self.gate.expect([name for name in expect_aux if name != "encoder" or self.driver.encoder_enabled])
        return self._run(self.gate.offer_feedback(fb.t, fb))

    def expire(self):
        """The lockstep wait timed out (wall clock): run the waiting update without its inputs.

        Until the next command the gate no longer waits for commands (the upstream is taken as gone).
        """
        fb = self.gate.expire(timed_out=True)
        return [] if fb is None else [self._update(fb)]

    def feedback_lost(self, now, reason):
        """The feedback stopped (the caller's watchdog): output off; returns the FAULT update to publish.

        ``now`` [s] stamps it; ``reason`` is its note. The next feedback sample resumes the updates.
        """
        applied, status = self.driver.off(now, reason)
        self.lost = True
        return Update(now, applied, status, self._diagnostics_due(status))

    # -- run-time changes ----------------------------------------------------------------------------------

    def set_config(self, config):
        """Apply a validated DriverConfig (from the next update on)."""
        self.driver.apply_config(config)

    def set_encoder(self, enabled):
        self.driver.encoder_enabled = bool(enabled)

    def set_command_timeout(self, seconds):
        self.driver.command_timeout = float(seconds)

    def set_sync(self, sync):
        self.gate.sync = bool(sync)

    def set_diagnostics_period(self, seconds):
        self.diagnostics_period = float(seconds)

    def set_parameters(self, values, sim_time=True):
        """Apply changed node parameters (``encoder``, ``command_timeout``, ``command_sync`` — effective with
        ``sim_time`` —, ``diagnostics_period``; the others are the caller's)."""
        for name, value in values.items():
            if name == "encoder":
                self.set_encoder(value)
            elif name == "command_timeout":
                self.set_command_timeout(value)
            elif name == "command_sync":
                self.set_sync(sim_time and bool(value))
            elif name == "diagnostics_period":
                self.set_diagnostics_period(value)

    def inject(self, kind, active, magnitude):
        """An InjectFault request, checked (:data:`~twm_driver_emu.interface.INJECT_FAULT`, the magnitude
        against its fault's :data:`~twm_driver_emu.interface.FAULT_MAGNITUDE` when injecting); returns
        (success, message)."""
        try:
            kind = INJECT_FAULT.check("fault", kind)
            INJECT_FAULT.check("active", active)
            magnitude = INJECT_FAULT.check("magnitude", magnitude)
            if active:
                field = FAULT_MAGNITUDE[kind]
                magnitude = field.check(magnitude, f"{INJECT_FAULT.qualified('magnitude')} ({field.text})")
        except Refused as exc:
            return False, self.inputs.refuse("inject_fault", exc)
        self.inputs.take("inject_fault")
        return self.driver.inject(kind, active, float(magnitude))

    def check_parameters(self, values):
        """:func:`check_parameters` under the present configuration, counting a refusal; its text or None."""
        reason = check_parameters(values, self.driver.cfg)
        if reason:
            self.inputs.refuse("parameters", reason)
        else:
            self.inputs.take("parameters")
        return reason

    def refusal_diagnostics(self, hardware_id, node_name="twm_driver"):
        """One ``/diagnostics`` status (DiagnosticStatus fields) per input refused since the last call: level
        WARN, the refusal as the message (input, field, value, allowed range), the input counts as values."""
        reports = self.inputs.reports()
        if not reports:
            return []
        values = [(k, value_text(v)) for k, v in self.inputs.values().items()]
        return [{"level": bytes([1]), "name": f"{node_name}: inputs", "message": f"refused: {text}",
                 "hardware_id": hardware_id, "values": values} for text in reports]

    # -- the update ----------------------------------------------------------------------------------------

    def _run(self, ready):
        return [self._update(fb) for fb in ready]

    def _update(self, fb):
        t = fb.t
        if self._encoder_samples:
            keep = []
            for sample in self._encoder_samples:
                if sample[0] <= t:
                    self.driver.encoder_sample(*sample)
                else:
                    keep.append(sample)
            self._encoder_samples = keep
        if self._temperature_samples:
            due = [s for s in self._temperature_samples if s[0] <= t]
            if due:
                self.driver.temperature_sample(*due[-1])
            self._temperature_samples = [s for s in self._temperature_samples if s[0] > t]
        applied, status = self.driver.update(fb)
        self.lost = False
        self._last = Update(t, applied, status, self._diagnostics_due(status))
        return self._last

    def _diagnostics_due(self, status):
        key = (status.state, status.fault_flags, status.level, tuple(n.split(":")[0] for n in status.notes))
        last, period = self._last_diagnostics, self.diagnostics_period
        if last is None or key != last[0] or (period > 0.0 and status.t - last[1] >= period - 1e-9):
            self._last_diagnostics = (key, status.t)
            return True
        return False


def from_parameters(params, sim_time=True):
    """(:class:`DriverRuntime`, its DriverConfig) for parameter values ``params`` (missing ones: the defaults),
    as the node builds them; ``sim_time``: the node's use_sim_time (lockstep needs it and ``command_sync``)."""
    node, config = node_parameters(params)
    runtime = DriverRuntime(config, encoder=node["encoder"], command_timeout=node["command_timeout"],
                            seed=node["noise_seed"], sync=sim_time and node["command_sync"],
                            diagnostics_period=node["diagnostics_period"])
    return runtime, config


def value_text(value):
    """A diagnostics value as text: floats with 6 significant digits ("nan" for NaN), others as ``str``."""
    if isinstance(value, float):
        return "nan" if math.isnan(value) else f"{value:.6g}"
    return str(value)


def diagnostic_values(status):
    """The key -> text pairs of a status's /diagnostics record (DiagnosticStatus.values), in order."""
    values = {
        "state": status.state_name, "frequency": status.frequency, "amplitude_a": status.amplitude_a,
        "amplitude_b": status.amplitude_b, "phase_b": status.phase_b, "frequency_floor": status.frequency_floor,
        "resonance_estimate": status.resonance_estimate, "sensor_amplitude": status.sensor_amplitude,
        "sensor_amplitude_target": status.sensor_amplitude_target, "supply_voltage": status.supply_voltage,
        "supply_current": status.supply_current, "motor_temperature": status.motor_temperature,
        "active_faults": ",".join(status.active_faults), **status.values,
    }
    return {key: value_text(value) for key, value in values.items()}
