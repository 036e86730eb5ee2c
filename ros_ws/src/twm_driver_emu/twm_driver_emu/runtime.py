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

from twm_driver_emu.driver import Applied, Driver, Status, load_config
from twm_driver_emu.lockstep import LockstepGate

#: The auxiliary inputs, by the names the lockstep gate and ``feedback(expect_aux=...)`` use.
AUX_INPUTS = ("encoder", "temperature")
#: The driver node's own parameters: name -> (default, description, read only). The settings of its
#: configuration file are parameters too, named ``section.key`` (:meth:`DriverConfig.flat`).
NODE_PARAMETERS = {
    "preset": ("usr60", "motor preset: selects twm_driver_emu/config/<preset>.yaml", True),
    "rotor": ("", "rotor of the preset (lowest stable frequency, calibration); empty: the file's default", True),
    "encoder": (False, "use the encoder input (joint_states position): speed loops, encoder stall detection", False),
    "joint_name": ("", "joint of joint_states that is the encoder shaft; empty: the first joint", False),
    "command_timeout": (0.5, "output off (TIMEOUT) without a DriverCommand for this long [s]; 0: no watchdog", False),
    "command_sync": (True, "with use_sim_time: wait for a DriverCommand stamped >= t before each update", False),
    "command_sync_timeout": (5.0, "stop waiting for the upstream after this long [s, wall clock]", False),
    "feedback_timeout": (2.0, "output off and FAULT without ElectricalFeedback for this long [s] (a peer may pause "
                         "for up to 1 s under load)", False),
    "noise_seed": (0, "seed of the injected sensor noise", True),
    "diagnostics_period": (1.0, "period of /diagnostics between events [s of feedback time]", False),
}
#: Node parameters that must be a float >= 0 [s].
DURATIONS = ("command_timeout", "command_sync_timeout", "feedback_timeout", "diagnostics_period")


def stamp_seconds(sec, nanosec):
    """A header stamp in seconds, as the driver reads every stamp (``sec + 1e-9 nanosec``)."""
    return sec + 1e-9 * nanosec


def node_parameters(params):
    """(node parameters with their defaults, the configuration they and the ``section.key`` settings in
    ``params`` select). Raises KeyError/TypeError/ValueError naming a bad name or value."""
    node = {name: params.get(name, default) for name, (default, _, _) in NODE_PARAMETERS.items()}
    base = load_config(node["preset"], node["rotor"])
    settings = {k: v for k, v in params.items() if k not in NODE_PARAMETERS and k != "use_sim_time"}
    unknown = sorted(set(settings) - set(base.flat()))
    if unknown:
        raise KeyError(f"unknown driver parameter(s) {', '.join(unknown)}")
    return node, base.with_overrides(settings)


def check_durations(values):
    """The reason a change of node parameters is refused, or None."""
    for name in DURATIONS:
        if name in values and not (isinstance(values[name], float) and math.isfinite(values[name])
                                   and values[name] >= 0.0):
            return f"{name} must be a float >= 0"
    return None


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
    """

    def __init__(self, config, *, encoder=False, command_timeout=0.5, seed=0, sync=False, diagnostics_period=1.0):
        self.driver = Driver(config, encoder=encoder, command_timeout=command_timeout, seed=seed)
        self.gate = LockstepGate(sync, aux_names=AUX_INPUTS)
        self.diagnostics_period = float(diagnostics_period)
        self.lost = False
        self._encoder_samples = []  # (t [s], position [rad]) not yet given to the driver
        self._temperature_samples = []  # (t [s], degC)
        self._last = None  # the Update of the last feedback sample processed
        self._last_diagnostics = None  # (what a change is judged by, status t [s]) of the last record

    # -- inputs: each returns the updates it made due, oldest first -------------------------------------------

    def command(self, cmd):
        """A DriverCommand (``cmd.t``: its stamp, or its arrival time when unstamped [s])."""
        self.driver.command(cmd)
        return self._run(self.gate.offer_command(cmd.t))

    def encoder(self, t, position):
        """An encoder sample: shaft position [rad] at ``t`` [s]; ignored while the encoder is off."""
        if not self.driver.encoder_enabled:
            return []
        self._encoder_samples.append((t, position))
        return self._run(self.gate.offer_aux("encoder", t))

    def temperature(self, t, celsius):
        """A sample of the motor's temperature sensor [degC] at ``t`` [s]."""
        self._temperature_samples.append((t, celsius))
        return self._run(self.gate.offer_aux("temperature", t))

    def feedback(self, fb, expect_aux=()):
        """An ElectricalFeedback sample (:class:`~twm_driver_emu.driver.Feedback`, ``fb.t`` its stamp [s]).

        ``expect_aux``: before the first update, the auxiliary inputs (:data:`AUX_INPUTS`) that will deliver a
        sample stamped like it (their publishers are on the graph), which the first update then waits for in
        lockstep; later updates learn that from the stamps. A sample with the stamp last answered is answered
        again (``repeat``); an older one is ignored.
        """
        last = self._last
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
        """An InjectFault request; returns (success, message)."""
        return self.driver.inject(kind, active, magnitude)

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
