"""The driver: state machine and control laws of a Shinsei-style traveling-wave-motor driver.

Pure logic, SI units, no ROS. The node calls :meth:`Driver.command` for each DriverCommand,
:meth:`Driver.encoder_sample` / :meth:`Driver.temperature_sample` for the optional encoder and the motor's
temperature sensor, and :meth:`Driver.update` once per ElectricalFeedback sample; ``update`` returns the
output to apply (the DriveCommand, stamped with the feedback's time) and the status. Identical input
sequences give identical outputs (the only randomness, injected sensor noise, is seeded).

What it does is described in the package README ("Driver (twm_driver_emu)"); in short:

* start-up: the output ramps up at ``frequency.start_hz`` (above resonance), dwells briefly (the sensor
  phase there is the phase-lock reference), then the frequency sweeps down until the tracking target is
  reached (state SWEEPING), and the tracking loop takes over (TRACKING);
* tracking modes: amplitude hold (an integral loop moves the frequency to hold the sensor-electrode
  amplitude at its target), phase lock (the same on the sensor phase shift from its start-frequency value),
  fixed frequency (open loop, as the thesis's laboratory rack);
* speed modes: open loop (the setpoint maps through the factory calibration onto the amplitude target, or
  the drive voltage), or with the encoder a PI speed loop acting on frequency, phase difference or amplitude;
* protections: frequency floor, pull-out detection and recovery, over-temperature derating and shutdown,
  stall, command timeout, sensor/phase/supply/amplifier faults.
"""

import math
from bisect import bisect_left
from dataclasses import dataclass, field
from enum import Enum
from types import SimpleNamespace

from .constants import STATE_NAMES, Fault, Injection, SpeedMode, State, TrackingMode, fault_names
from .faults import FaultConditions
from .output_stage import Applied, OutputStage, bus_voltage
from .protections import Debounce, PulloutDetector, ResonanceEstimator, ThermalProtection, thermal_scale
from .signals import PI, Encoder, LowPass, PhasorLowPass, Scatter, clamp, rate_limit, wrap

NAN = math.nan
#: Dwell at the start frequency once the output is up: settles the vibration, measures the phase reference [s].
START_DWELL_S = 0.05
#: The sensor noise estimate must stay above its threshold this long before SENSOR_NOISY is flagged [s].
NOISE_CONFIRM_S = 0.3
#: Time constant of the sensor-noise and current-scatter estimates [s].
SCATTER_FILTER_S = 0.5
#: The feedback may show the motor as an output this old left it (a late or paused peer) [s]: the sensor,
#: phase and pull-out checks wait this long (at least three sample periods) after the output rose to where
#: they apply and after a gap in the feedback.
OUTPUT_LAG_S = 0.1
#: The fault bits as plain ints, by name (IntFlag arithmetic costs about a microsecond an operation).
BIT = SimpleNamespace(**{f.name: int(f) for f in Fault})
#: Faults that stop the output while latched.
STOPPING = BIT.SENSOR_DISCONNECTED | BIT.PHASE_LOST | BIT.AMPLIFIER | BIT.STALL | BIT.PULLOUT
#: Latched faults that clearing an injection (InjectFault.fault) resets.
CLEARS = {int(Injection.SENSOR_DISCONNECTED): BIT.SENSOR_DISCONNECTED, int(Injection.PHASE_LOST): BIT.PHASE_LOST,
          int(Injection.AMPLIFIER_FAULT): BIT.AMPLIFIER}
#: The modes by value (an enum call costs about a microsecond).
TRACKING_MODES = {int(m): m for m in TrackingMode}
SPEED_MODES = {int(m): m for m in SpeedMode}


@dataclass
class Feedback:
    """One ElectricalFeedback sample in SI units; ``t`` is its stamp [s]."""

    t: float
    sensor_available: bool = True
    sensor_amplitude: float = NAN
    sensor_phase: float = NAN
    current_amplitude_a: float = 0.0
    current_phase_a: float = 0.0
    current_amplitude_b: float = 0.0
    current_phase_b: float = 0.0
    input_power: float = 0.0


@dataclass
class Command:
    """One DriverCommand; ``t`` is its stamp (or arrival time) [s]."""

    t: float
    enable: bool = False
    direction: int = 1
    speed_setpoint: float = 0.0
    tracking_mode: int = TrackingMode.AMPLITUDE_HOLD
    speed_mode: int = SpeedMode.OPEN_LOOP
    fixed_frequency: float = 0.0


@dataclass(slots=True)
class Status:
    """DriverStatus fields plus what the diagnostics report."""

    t: float
    state: int
    state_name: str
    tracking_mode: int
    speed_mode: int
    frequency: float
    amplitude_a: float
    amplitude_b: float
    phase_b: float
    speed_setpoint: float
    speed_measured: float
    sensor_amplitude_target: float
    sensor_amplitude: float
    sensor_phase: float
    resonance_estimate: float
    frequency_floor: float
    supply_voltage: float
    supply_current: float
    motor_temperature: float
    fault_flags: int
    active_faults: list
    # diagnostics
    level: int = 0  # 0 OK, 1 WARN, 2 ERROR
    message: str = ""
    notes: list = field(default_factory=list)
    values: dict = field(default_factory=dict)


class Run(Enum):
    OFF = "off"
    IDLE = "idle"
    SWEEP = "sweep"
    TRACK = "track"
    REVERSE = "reverse"
    RECOVER = "recover"


#: The State a run state reports (TRACK: DERATED while derating).
RUN_STATE = {Run.OFF: State.DISABLED, Run.IDLE: State.IDLE, Run.SWEEP: State.SWEEPING, Run.TRACK: State.TRACKING,
             Run.REVERSE: State.REVERSING, Run.RECOVER: State.PULLOUT_RECOVERY}


class _Step:
    """What one control step has found so far, handed from phase to phase of :meth:`Driver.update`.

    measure: ``t`` stamp [s], ``dt`` time since the last step [s], ``notes`` (status notes, in order), ``m``
    the :class:`~.faults.Measurement`, ``prev`` the Applied that produced this feedback, ``raw_ok`` (the sensor
    reading is usable), ``a_f``/``ph_f`` filtered sensor amplitude [V] and phase [rad], ``sigma`` sensor noise
    std [V], ``scatter`` relative fluctuation of the phase currents, ``gain_factor`` of the tracking loops,
    ``v_prev``/``v_mean`` output amplitude before / after a lost phase [V], ``v_seen`` the part of it the
    motor's phase currents show [V], ``checking`` (the output is high enough for the sensor, phase and
    pull-out checks),
    ``gain``/``raw_gain`` filtered / unfiltered sensor-to-drive gain, ``v_bus`` [V], ``i_supply`` [A], ``speed``
    encoder speed [rad/s] (NaN without encoder), ``temperature`` [degC], ``derate`` factor, ``shutdown``
    (over-temperature), ``scale`` thermal frequency scale, ``floor`` frequency floor [Hz];
    protect: ``open_cond`` (implausibly low sensor reading), ``i_max`` largest phase current [A], ``warn``
    (warning fault bits);
    state: ``tracking``/``speed_mode`` in effect, ``direction`` (+1/-1), ``setpoint`` [rad/s], ``display``
    (State to report, None: from the run state), ``running``, and the defaults of the targets below;
    targets: ``a_target`` sensor amplitude [V], ``phase_target``/``phase_shift`` [rad], ``v_work`` drive voltage
    [V], ``phase_mag`` |phase_b| [rad], ``speed_dir`` speed in the commanded direction and ``error`` of the
    speed loop [rad/s];
    output: ``warn_sat`` (saturated), ``amp_a``/``amp_b`` applied amplitudes [V].
    """

    __slots__ = (
        "t", "dt", "notes", "m", "prev", "raw_ok", "a_f", "ph_f", "sigma", "scatter", "gain_factor", "v_prev", "v_mean",
        "v_seen",
        "checking", "gain", "raw_gain", "v_bus", "i_supply", "speed", "temperature", "derate", "shutdown", "scale",
        "floor", "open_cond", "i_max", "warn",
        "tracking", "speed_mode", "direction", "setpoint", "display", "running",
        "a_target", "phase_target", "phase_shift", "v_work", "phase_mag", "speed_dir", "error",
        "warn_sat", "amp_a", "amp_b",
    )  # fmt: skip


def interp(x, xs, ys):
    """Piecewise-linear interpolation on increasing ``xs``, clamped at the ends (NaN: the last value)."""
    if x <= xs[0]:
        return ys[0]
    if not x <= xs[-1]:
        return ys[-1]
    i = bisect_left(xs, x)
    w = (x - xs[i - 1]) / (xs[i] - xs[i - 1])
    return ys[i - 1] + w * (ys[i] - ys[i - 1])


class Driver:
    """Emulated drive electronics for one motor (configuration :class:`~.config.DriverConfig`).

    Parameters
    ----------
    config : DriverConfig
    encoder : bool
        Use the encoder input (:meth:`encoder_sample`): closed speed loops and encoder-based stall detection.
    command_timeout : float
        Output off (TIMEOUT) when no command is newer than this [s]; 0 disables the watchdog.
    seed : int
        Seed of the injected sensor noise.
    """

    def __init__(self, config, *, encoder=False, command_timeout=0.5, seed=0):
        config.validate()
        self.cfg = config
        self.encoder_enabled = bool(encoder)
        self.command_timeout = float(command_timeout)
        self.faults = FaultConditions(seed, config.protection.sensor_open_noise_v)
        self.stage = OutputStage(config)
        self.encoder = Encoder(config.speed_loop.encoder_counts_per_rev, config.speed_loop.speed_filter_s)
        self.sensor = PhasorLowPass(config.tracking.sensor_filter_s)
        self.sensor_scatter = Scatter(SCATTER_FILTER_S)  # noise of the sensor reading [V]
        self.current_scatter = (Scatter(SCATTER_FILTER_S), Scatter(SCATTER_FILTER_S))  # of each phase current [A]
        self.unstable_ref_hz = -math.inf  # highest frequency a contact instability was seen at (reference T)
        self.resonance = ResonanceEstimator(config)
        self.pullout = PulloutDetector(config)
        self.thermal = ThermalProtection(config)
        self.pi_f = PI(0.0, 0.0, 0.0, 1.0)
        self.pi_phase = PI(0.0, 0.0, 0.0, 1.0)
        self.pi_amp = PI(0.0, 0.0, 0.0, 1.0)
        self.db_sensor = Debounce(config.protection.sensor_open_time_s)
        self.db_phase = Debounce(config.protection.phase_loss_time_s)
        self.db_stall = Debounce(config.protection.stall_time_s)
        self.db_noise = Debounce(NOISE_CONFIRM_S)
        self.db_vibration = Debounce(config.protection.vibration_limit_time_s)
        self.db_unstable = Debounce(config.protection.instability_time_s)
        self.temperature = NAN
        self.cmd = None
        self.enable_edge = False
        self.t = NAN
        self.period = LowPass(1.0)  # the typical time between feedback samples [s]
        self.admittance = LowPass(1.0)  # mean phase current per volt of output while tracking [A/V]
        self.checks_from = math.inf  # feedback time from which the output-dependent checks apply [s]
        self.run = Run.OFF
        self.direction = 1
        self.f_cmd = config.frequency.start_hz
        self.latched = 0  # latched fault bits
        self.uv_lockout = False
        self.pullout_times = []
        self.pullout_count = 0
        self.phase_ref = NAN
        self.phase_shift_at_reversal = 0.0
        self.dwell = 0.0
        self.reverse_step = ""
        self.reverse_wait = 0.0
        self.noisy = False
        self.at_floor = False
        self.target_unreached = False
        self.modes = None
        self.applied = Applied(False, 0.0, 0.0, config.frequency.start_hz, math.pi / 2)
        self.apply_config(config)

    # -- inputs ---------------------------------------------------------------------------------------------

    def apply_config(self, config):
        """Use a new configuration (run-time parameter change); the state is kept."""
        config.validate()
        self.cfg = config
        p, sl = config.protection, config.speed_loop
        for part in (self.stage, self.resonance, self.thermal):
            part.cfg = config
        self.pullout.fraction = p.pullout_gain_fraction
        self.pullout.hysteresis = p.pullout_hysteresis_hz
        self.pullout.peak.window = p.pullout_window_s
        self.db_sensor.hold, self.db_phase.hold, self.db_stall.hold = (
            p.sensor_open_time_s, p.phase_loss_time_s, p.stall_time_s)
        self.db_vibration.hold, self.db_unstable.hold = p.vibration_limit_time_s, p.instability_time_s
        self.encoder.resolution = 2.0 * math.pi / sl.encoder_counts_per_rev
        self.encoder.filter.tau = sl.speed_filter_s
        self.faults.open_noise_v = p.sensor_open_noise_v
        tc = config.tracking
        self.lowest_stable_hz = config.lowest_stable_hz
        self.a_rated = interp(tc.rated_speed_rad_s, tc.calibration_speed_rad_s, tc.calibration_sensor_v)

    def command(self, cmd):
        if cmd.enable and (self.cmd is None or not self.cmd.enable):
            self.enable_edge = True
        self.cmd = cmd

    def encoder_sample(self, t, position):
        self.encoder.update(t, position)

    def temperature_sample(self, t, celsius):
        self.temperature = float(celsius)

    def inject(self, kind, active, magnitude=0.0):
        """An InjectFault request; returns (success, message). Clearing a fault also resets its latch."""
        ok, message = self.faults.inject(kind, active, magnitude)
        if ok and not active:
            kind = int(kind)
            self.latched &= ~CLEARS.get(kind, 0)
            if kind == Injection.SENSOR_DISCONNECTED:
                self.db_sensor.reset()
            if kind == Injection.PHASE_LOST:
                self.db_phase.reset()
        return ok, message

    # -- helpers --------------------------------------------------------------------------------------------

    def _effective_modes(self, notes):
        cmd, cfg = self.cmd, self.cfg
        try:
            tracking = TRACKING_MODES[int(cmd.tracking_mode)]
        except (KeyError, ValueError):
            notes.append(f"unknown tracking_mode {cmd.tracking_mode}: amplitude hold")
            tracking = TrackingMode.AMPLITUDE_HOLD
        try:
            speed_mode = SPEED_MODES[int(cmd.speed_mode)]
        except (KeyError, ValueError):
            notes.append(f"unknown speed_mode {cmd.speed_mode}: open loop")
            speed_mode = SpeedMode.OPEN_LOOP
        if not cfg.sensor_electrode and tracking is not TrackingMode.FIXED_FREQUENCY:
            notes.append("no sensor electrode on this motor: fixed frequency")
            tracking = TrackingMode.FIXED_FREQUENCY
        if speed_mode is not SpeedMode.OPEN_LOOP:
            if not self.encoder_enabled:
                notes.append("closed speed modes need the encoder (parameter encoder): open loop")
                speed_mode = SpeedMode.OPEN_LOOP
            elif not math.isfinite(self.encoder.speed):
                notes.append("no encoder samples yet: open loop")
                speed_mode = SpeedMode.OPEN_LOOP
        return tracking, speed_mode

    def _fixed_frequency(self, notes):
        f = self.cmd.fixed_frequency
        lo, hi = self.cfg.frequency.band_hz
        if not (math.isfinite(f) and lo <= f <= hi):
            notes.append(f"fixed_frequency {f:g} Hz outside the band {lo:g}-{hi:g} Hz: "
                         f"{self.cfg.frequency.default_fixed_hz:g} Hz")
            f = self.cfg.frequency.default_fixed_hz
        return f

    def _start_sweep(self, run=Run.SWEEP):
        self.run = run
        self.f_cmd = self.cfg.frequency.start_hz
        self.jump = True
        self.dwell = 0.0
        self.phase_ref = NAN
        self.resonance.start_sweep()
        self.pullout.reset()
        self.target_unreached = False
        self.db_stall.reset()

    def _stop(self):
        self.run = Run.OFF
        self.stage.off()
        self.pullout.reset()
        self.db_stall.reset()
        self.reverse_step = ""

    def _on_pullout(self, t, f_po, temperature, notes):
        p = self.cfg.protection
        self.pullout_count += 1
        self.pullout_times = [x for x in self.pullout_times if x > t - p.pullout_period_s] + [t]
        self.resonance.pullout(f_po, temperature)
        self._reset_scatter()
        notes.append(f"pull-out at {f_po:.0f} Hz: jumped to {self.cfg.frequency.start_hz:.0f} Hz, re-sweeping")
        if len(self.pullout_times) > p.max_pullouts:
            self.latched |= BIT.PULLOUT
        self._start_sweep(Run.RECOVER)

    def _reset_scatter(self):
        """Forget the noise and fluctuation estimates (the operating point jumped)."""
        self.sensor_scatter.reset()
        for c in self.current_scatter:
            c.reset()
        self.db_noise.reset()
        self.noisy = False

    def _enter_track(self, tracking, speed_mode, a_f, v_work):
        self.resonance.end_sweep(self.f_cmd, self.temperature)
        self.run = Run.TRACK
        self._reset_loops(tracking, speed_mode, a_f, v_work)

    def _reset_loops(self, tracking, speed_mode, a_f, v_work):
        """Bumpless start of the speed loops from the present actuator values."""
        self.pi_f.reset(self.f_cmd)
        self.pi_phase.reset(abs(self.stage.phase) if self.stage.amplitude > 0 else math.pi / 2)
        if tracking is TrackingMode.AMPLITUDE_HOLD:
            self.pi_amp.reset(a_f if math.isfinite(a_f) else 0.0)
        else:
            self.pi_amp.reset(v_work)
        self.modes = (tracking, speed_mode)

    # -- the control step -----------------------------------------------------------------------------------

    def update(self, fb):
        """One control step on an ElectricalFeedback sample; returns (Applied, Status).

        The step runs in phases, each reading what the earlier ones left in a :class:`_Step`: measure,
        protect, state, targets, output, status.
        """
        s = _Step()
        self._measure(s, fb)
        self._protect(s)
        self._state(s)
        self._targets(s)
        self._output(s)
        return self.applied, self._status(s)

    def _measure(self, s, fb):
        """Time step, sensor filter and noise estimate, gains, bus voltage, encoder speed, temperature, floor."""
        cfg = self.cfg
        p, o, tc = cfg.protection, cfg.output, cfg.tracking
        t = float(fb.t)
        s.t = t
        # the step's time: after a gap in the feedback (a paused peer) at most three typical periods, so that
        # loops and debounces do not take the gap for time they acted or a condition lasted
        gap = t - self.t if math.isfinite(self.t) else 0.0
        typical = self.period.value if math.isfinite(self.period.value) else 0.25
        s.dt = dt = clamp(gap, 0.0, min(3.0 * typical, 0.25))
        if gap > 0.0 and gap <= 3.0 * typical:
            self.period.update(gap, gap)
        self.t = t if not math.isfinite(self.t) else max(t, self.t)
        s.notes = []
        self.jump = False
        s.m = m = self.faults.measure(fb)
        s.prev = prev = self.applied

        amp = m.sensor_amplitude
        s.raw_ok = raw_ok = m.sensor_available and math.isfinite(amp) and math.isfinite(m.sensor_phase)
        # noise of the sensor reading and fluctuation of the phase currents while tracking (the output is
        # steady then): injected noise is in the sensor channel only, a vibration that will not settle (a
        # contact instability) in both
        counting = dt if self.run is Run.TRACK else 0.0
        s.sigma = sigma = self.sensor_scatter.update(amp if raw_ok else NAN, counting)
        scatter = 0.0
        for current, estimate in zip((m.current_a, m.current_b), self.current_scatter, strict=True):
            spread = estimate.update(current, counting)
            scatter = max(scatter, spread / current if current > 0.0 else 0.0)
        s.scatter = scatter
        self.sensor.tau = tc.noisy_filter_s if self.noisy else tc.sensor_filter_s
        self.sensor.update(amp, m.sensor_phase, dt)
        a_f, ph_f = self.sensor.polar()
        s.a_f, s.ph_f = a_f, ph_f
        if math.isfinite(a_f) and a_f > 1.0:
            motor = scatter >= 0.5 * p.instability_current_fraction
            if self.db_noise.update(sigma > p.noise_warn_fraction * a_f and not motor, dt):
                self.noisy = True
            elif sigma < 0.5 * p.noise_warn_fraction * a_f or motor:
                self.noisy = False
        s.gain_factor = tc.noisy_gain_factor if self.noisy else 1.0

        s.v_prev = v_prev = self.stage.amplitude  # what produced this feedback (before a lost phase is zeroed)
        s.v_mean = v_mean = 0.5 * (prev.amplitude_a + prev.amplitude_b) if prev.enable else 0.0
        # the output-dependent checks: once the output has been high enough, with regular feedback, for as long
        # as the feedback may lag it
        high = prev.enable and v_prev >= p.min_check_voltage_fraction * o.voltage_peak
        if not high:
            self.checks_from = math.inf
        elif gap > 3.0 * typical or self.checks_from == math.inf:
            self.checks_from = t + max(OUTPUT_LAG_S, 3.0 * typical)
        # the drive the motor shows: the phase currents say how much of the output it has seen (a late peer's
        # feedback reflects an older output; the capacitive current follows the voltage at once)
        i_mean = 0.5 * (m.current_a + m.current_b)
        y = self.admittance.value
        s.v_seen = v_seen = min(v_mean, i_mean / y) if math.isfinite(y) and y > 0.0 else v_mean
        s.checking = checking = (high and t >= self.checks_from - 1e-9
                                 and v_seen >= p.min_check_voltage_fraction * o.voltage_peak)
        s.gain = a_f / v_seen if (checking and math.isfinite(a_f)) else NAN
        # unfiltered gain for the pull-out watch: a collapse must be seen at once, noise cannot fake a halving
        s.raw_gain = amp / v_seen if (checking and raw_ok) else NAN
        s.v_bus, s.i_supply = bus_voltage(cfg, self.faults.supply_sag, m.input_power, m.current_a, m.current_b)
        s.speed = self.encoder.speed if self.encoder_enabled else NAN
        s.temperature = temperature = self.temperature
        s.derate, s.shutdown = self.thermal.update(temperature)
        s.scale = scale = thermal_scale(cfg, temperature)
        s.floor = self._floor(temperature, scale)

    def _floor(self, temperature, scale):
        """The frequency floor [Hz]: the resonance estimator's (band, resonance + margin, lowest stable
        frequency), and above where a contact instability was seen."""
        floor = self.resonance.floor(temperature, scale, self.lowest_stable_hz)
        if self.unstable_ref_hz > 0.0:
            fc = self.cfg.frequency
            floor = min(max(floor, self.unstable_ref_hz * scale + self.cfg.protection.instability_margin_hz),
                        fc.start_hz)
        return floor

    def _protect(self, s):
        """Latch reset on an enable edge, fault detection, warnings."""
        cfg = self.cfg
        p, o = cfg.protection, cfg.output
        m, dt, checking, v_prev, v_mean, v_bus = s.m, s.dt, s.checking, s.v_prev, s.v_mean, s.v_bus
        # an enable edge resets latched faults (detected again if the cause persists)
        if self.enable_edge:
            self.latched = 0
            self.db_sensor.reset()
            self.db_phase.reset()
            self.db_stall.reset()
            self.db_vibration.reset()
            self.db_unstable.reset()
            self.pullout_times = []
            self.enable_edge = False

        warn = 0
        s.open_cond = open_cond = False
        if cfg.sensor_electrode:
            s.open_cond = open_cond = checking and (
                not s.raw_ok or m.sensor_amplitude < p.sensor_open_ratio * s.v_seen)
            if checking and not open_cond and self.run is Run.TRACK and v_mean > 0.0:
                self.admittance.update(0.5 * (m.current_a + m.current_b) / v_mean, dt)
            if self.db_sensor.update(open_cond, dt):
                self.latched |= BIT.SENSOR_DISCONNECTED
            # the stator vibrating far beyond what the drive gives it (back-driven, or a contact instability
            # feeding its backward wave): the motor no longer follows its drive
            a_max = p.vibration_limit_ratio * max(cfg.tracking.calibration_sensor_v)
            over = checking and s.raw_ok and m.sensor_amplitude > a_max
            if self.db_vibration.update(over, dt):
                self.latched |= BIT.STALL
                s.notes.append(f"sensor {m.sensor_amplitude:.0f} V: the stator vibrates beyond its drive, output off")
            # a contact instability (squeal): the operating point will not settle; stay above where it was
            if self.db_unstable.update(self.run is Run.TRACK and checking and s.scatter > p.instability_current_fraction,
                                       dt):
                f_seen = s.prev.frequency
                self.unstable_ref_hz = max(self.unstable_ref_hz, f_seen / s.scale)
                self._reset_scatter()
                self.db_unstable.reset()
                s.floor = self._floor(s.temperature, s.scale)
                s.notes.append(f"contact instability at {f_seen:.0f} Hz: frequency floor raised to {s.floor:.0f} Hz")
            if self.noisy:
                warn |= BIT.SENSOR_NOISY
        if checking and v_prev > 0.0:
            ya, yb = m.current_a / v_prev, m.current_b / v_prev
            big = max(ya, yb)
            phase_cond = big > 0.0 and min(ya, yb) < p.phase_loss_ratio * big
        else:
            phase_cond = False
        if self.db_phase.update(phase_cond, dt):
            self.latched |= BIT.PHASE_LOST
        s.i_max = i_max = max(m.current_a, m.current_b)
        if self.faults.amplifier_tripped or (s.prev.enable and i_max > o.current_trip_a):
            self.latched |= BIT.AMPLIFIER
        sup = cfg.supply
        if v_bus < sup.undervoltage_trip_fraction * sup.voltage_v:
            self.uv_lockout = True
        elif self.uv_lockout and v_bus > sup.undervoltage_release_fraction * sup.voltage_v:
            self.uv_lockout = False
        if v_bus < sup.undervoltage_warn_fraction * sup.voltage_v or self.uv_lockout:
            warn |= BIT.SUPPLY_SAG
        if s.derate < 1.0 or s.shutdown:
            warn |= BIT.OVER_TEMPERATURE
        s.warn = warn
        if self.uv_lockout:
            s.notes.append(f"supply undervoltage lockout: bus {v_bus:.1f} V")
        if s.shutdown:
            s.notes.append(f"over-temperature shutdown at {s.temperature:.1f} degC")

    def _state(self, s):
        """The state machine: off, idle, (re)start a sweep or a reversal; the effective modes and setpoint."""
        tc, notes = self.cfg.tracking, s.notes
        cmd = self.cmd
        timed_out = (cmd is not None and self.command_timeout > 0.0 and s.t - cmd.t > self.command_timeout)
        stopping = self.latched & STOPPING != 0 or s.shutdown or self.uv_lockout
        s.tracking, s.speed_mode = tracking, speed_mode = (
            self._effective_modes(notes) if cmd is not None else (TrackingMode.AMPLITUDE_HOLD, SpeedMode.OPEN_LOOP))
        s.direction = direction = -1 if cmd is not None and cmd.direction < 0 else 1
        s.setpoint = setpoint = (
            max(0.0, cmd.speed_setpoint) if cmd is not None and math.isfinite(cmd.speed_setpoint) else 0.0)
        s.a_target = NAN
        s.phase_target = NAN
        s.v_work = self.cfg.output.voltage_peak
        s.phase_mag = math.pi / 2
        s.display = None

        if stopping or cmd is None or not cmd.enable or timed_out:
            self._stop()
            if stopping:
                s.display = State.FAULT
            elif timed_out:
                s.display = State.TIMEOUT
                notes.append(f"no DriverCommand for {s.t - cmd.t:.2f} s (command_timeout {self.command_timeout:g} s)")
            else:
                s.display = State.DISABLED
                if cmd is None:
                    notes.append("waiting for a DriverCommand")
        elif setpoint < tc.stop_below_rad_s:
            if self.run is not Run.OFF:
                self.run = Run.IDLE
            s.display = State.IDLE
            notes.append("idle: speed setpoint 0")
        else:
            if self.run in (Run.OFF, Run.IDLE):
                self.direction = direction
                self._start_sweep()
            elif direction != self.direction and self.run in (Run.SWEEP, Run.TRACK, Run.RECOVER):
                self.run = Run.REVERSE
                self.reverse_step = "down"
                self.phase_shift_at_reversal = wrap(s.ph_f - self.phase_ref) if math.isfinite(self.phase_ref) else 0.0
            if self.run is Run.TRACK and self.modes != (tracking, speed_mode):
                self._reset_loops(tracking, speed_mode, s.a_f, self.stage.amplitude)
        s.running = self.run in (Run.SWEEP, Run.TRACK, Run.RECOVER, Run.REVERSE)

    def _targets(self, s):
        """Targets of the present modes; the frequency and amplitude of the sweep, tracking or reversal; the
        floor; stall."""
        if not s.running:
            self.at_floor = False
            s.phase_shift = NAN
            if self.run is Run.IDLE:
                s.v_work = 0.0
            return
        self._mode_targets(s)
        self._watch_pullout(s)
        hold = s.open_cond  # an implausible sensor reading: hold the frequency while the sensor check decides
        if self.run in (Run.SWEEP, Run.RECOVER) and not hold:
            self._sweep(s)
        elif self.run is Run.TRACK and not hold:
            self._track(s)
        elif self.run is Run.REVERSE:
            self._reverse(s)
        # the floor binds every mode
        self.at_floor = self.f_cmd <= s.floor + 1e-6
        self.f_cmd = max(self.f_cmd, s.floor)
        if self.at_floor and self.run is Run.TRACK and s.tracking is not TrackingMode.FIXED_FREQUENCY:
            s.notes.append(f"at the frequency floor {s.floor:.0f} Hz")
        if self.run is Run.TRACK:
            self._watch_stall(s)

    def _mode_targets(self, s):
        """Sensor-amplitude, phase-shift, drive-voltage and phase targets of the tracking and speed modes."""
        cfg = self.cfg
        o, tc, sl = cfg.output, cfg.tracking, cfg.speed_loop
        tracking, speed_mode, setpoint, derate, dt = s.tracking, s.speed_mode, s.setpoint, s.derate, s.dt
        closed = speed_mode is not SpeedMode.OPEN_LOOP
        s.speed_dir = speed_dir = s.direction * s.speed if math.isfinite(s.speed) else NAN
        s.error = error = setpoint - speed_dir if closed else 0.0
        in_track = self.run is Run.TRACK
        if tracking is TrackingMode.AMPLITUDE_HOLD:
            s.v_work = o.voltage_peak
            a_max = tc.calibration_sensor_v[-1] * derate
            if speed_mode is SpeedMode.OPEN_LOOP:
                s.a_target = interp(setpoint, tc.calibration_speed_rad_s, tc.calibration_sensor_v) * derate
            elif speed_mode is SpeedMode.VIA_AMPLITUDE:
                self.pi_amp.kp, self.pi_amp.ki = sl.kp_amplitude_v, sl.ki_amplitude_v
                self.pi_amp.lo, self.pi_amp.hi = 0.0, a_max
                if in_track:
                    s.a_target = self.pi_amp.update(error, dt)
                else:
                    s.a_target = interp(setpoint, tc.calibration_speed_rad_s, tc.calibration_sensor_v) * derate
            elif speed_mode is SpeedMode.VIA_PHASE:
                s.a_target = self.a_rated * derate
        else:
            if tracking is TrackingMode.PHASE_LOCK:
                s_ref = setpoint if speed_mode is SpeedMode.OPEN_LOOP else tc.rated_speed_rad_s
                s.phase_target = interp(s_ref * derate, tc.calibration_speed_rad_s, tc.calibration_phase_shift_rad)
            if speed_mode is SpeedMode.OPEN_LOOP:
                s.v_work = o.voltage_peak * derate
            elif speed_mode is SpeedMode.VIA_AMPLITUDE:
                self.pi_amp.kp, self.pi_amp.ki = sl.kp_amplitude_v, sl.ki_amplitude_v
                self.pi_amp.lo, self.pi_amp.hi = o.min_voltage_peak, o.voltage_limit_peak * derate
                s.v_work = self.pi_amp.update(error, dt) if in_track else o.voltage_peak * derate
            else:
                s.v_work = o.voltage_peak * derate
        if speed_mode is SpeedMode.VIA_FREQUENCY:
            s.a_target = NAN
            s.v_work = o.voltage_peak * (1.0 if tracking is TrackingMode.AMPLITUDE_HOLD else derate)
        if speed_mode is SpeedMode.VIA_PHASE and in_track:
            self.pi_phase.kp, self.pi_phase.ki = sl.kp_phase_rad, sl.ki_phase_rad
            self.pi_phase.lo, self.pi_phase.hi = o.min_phase_rad, math.pi / 2
            s.phase_mag = self.pi_phase.update(error, dt)
        elif speed_mode is SpeedMode.VIA_PHASE:
            s.phase_mag = math.pi / 2
        s.phase_shift = (wrap(s.ph_f - self.phase_ref) if math.isfinite(self.phase_ref) and math.isfinite(s.ph_f)
                         else NAN)

    def _watch_pullout(self, s):
        """Pull-out: the sensor-to-drive gain collapses while the frequency goes down or holds.

        An implausibly low reading is the sensor-open check's, not a pull-out: a pulled-out stator still
        vibrates on the lower branch.
        """
        if (self.cfg.sensor_electrode and self.run in (Run.SWEEP, Run.TRACK, Run.RECOVER)
                and math.isfinite(s.raw_gain) and self.dwell >= START_DWELL_S and not s.open_cond):
            f_po = self.pullout.update(s.t, s.raw_gain, s.prev.frequency)
            if f_po is not None:
                self._on_pullout(s.t, f_po, s.temperature, s.notes)

    def _sweep(self, s):
        """Start-up (and recovery) sweep: ramp up, dwell, then down until the tracking target is reached."""
        fc, tc = self.cfg.frequency, self.cfg.tracking
        tracking, speed_mode, a_f, a_target, dt = s.tracking, s.speed_mode, s.a_f, s.a_target, s.dt
        target_v = min(s.v_work, self.stage.v_max)
        if self.stage.amplitude >= 0.98 * target_v - 1e-9:
            self.dwell += dt
        if self.dwell < START_DWELL_S:
            return
        if not math.isfinite(self.phase_ref) and math.isfinite(s.ph_f):
            self.phase_ref = s.ph_f
            s.phase_shift = 0.0
        phase_shift, phase_target = s.phase_shift, s.phase_target
        done = False
        closeness = 1.0
        if speed_mode is SpeedMode.VIA_FREQUENCY:
            done = s.speed_dir >= s.setpoint
        elif tracking is TrackingMode.AMPLITUDE_HOLD:
            done = math.isfinite(a_f) and a_f >= tc.sweep_done_fraction * a_target
            if math.isfinite(a_f) and a_target > 0:
                closeness = clamp(2.0 * (1.0 - a_f / a_target), 0.1, 1.0)
        elif tracking is TrackingMode.PHASE_LOCK:
            done = math.isfinite(phase_shift) and phase_shift <= phase_target
            if math.isfinite(phase_shift) and phase_target < 0:
                closeness = clamp(2.0 * (1.0 - phase_shift / phase_target), 0.1, 1.0)
        else:
            fixed = self._fixed_frequency(s.notes)
            done = self.f_cmd <= fixed
        if math.isfinite(s.gain):
            self.resonance.add_sweep_sample(s.prev.frequency, s.gain)
        if not done:
            self.f_cmd -= fc.sweep_rate_hz_per_s * closeness * dt
            if self.f_cmd <= s.floor:
                self.f_cmd = s.floor
                done = True
                self.target_unreached = True
        if done:
            self._enter_track(tracking, speed_mode, a_f, self.stage.amplitude)

    def _track(self, s):
        """One step of the tracking loop of the present modes."""
        fc, tc, sl = self.cfg.frequency, self.cfg.tracking, self.cfg.speed_loop
        tracking, speed_mode, dt = s.tracking, s.speed_mode, s.dt
        max_step = fc.slew_hz_per_s * dt
        if speed_mode is SpeedMode.VIA_FREQUENCY:
            self.pi_f.kp, self.pi_f.ki = sl.kp_frequency_hz, sl.ki_frequency_hz
            self.pi_f.lo, self.pi_f.hi = s.floor, fc.start_hz
            self.f_cmd = rate_limit(self.f_cmd, self.pi_f.update(-s.error, dt), fc.slew_hz_per_s, dt)
        elif tracking is TrackingMode.AMPLITUDE_HOLD:
            if math.isfinite(s.a_f):
                rel = (s.a_target - s.a_f) / max(s.a_target, 1.0)
                step = tc.amplitude_gain_hz_per_s * s.gain_factor * rel * dt
                self.f_cmd -= clamp(step, -max_step, max_step)
        elif tracking is TrackingMode.PHASE_LOCK:
            if math.isfinite(s.phase_shift):
                err = s.phase_shift - s.phase_target
                step = tc.phase_gain_hz_per_s_per_rad * s.gain_factor * err * dt
                self.f_cmd -= clamp(step, -max_step, max_step)
        else:
            self.f_cmd = rate_limit(self.f_cmd, self._fixed_frequency(s.notes), fc.slew_hz_per_s, dt)
        self.f_cmd = min(self.f_cmd, fc.start_hz)
        if tracking is not TrackingMode.FIXED_FREQUENCY and speed_mode is not SpeedMode.VIA_FREQUENCY:
            self.resonance.track(s.prev.frequency, s.temperature, dt)

    def _reverse(self, s):
        """Reversal: ramp down, flip the phase at zero output, wait for the shaft to slow, ramp up, dwell."""
        p = self.cfg.protection
        if self.reverse_step == "down":
            s.v_work = 0.0
            if self.stage.amplitude <= 0.0:
                self.direction = s.direction
                self.reverse_step, self.reverse_wait = "wait", 0.0
        if self.reverse_step == "wait":
            s.v_work = 0.0
            self.reverse_wait += s.dt
            slow = not math.isfinite(s.speed) or abs(s.speed) < p.reversal_speed_rad_s
            if slow or self.reverse_wait >= p.reversal_max_wait_s:
                self.reverse_step, self.dwell = "up", 0.0
                self.pullout.reset()
        elif self.reverse_step == "up":
            if self.stage.amplitude >= 0.98 * min(s.v_work, self.stage.v_max) - 1e-9:
                self.dwell += s.dt
            if self.dwell >= START_DWELL_S:
                if math.isfinite(s.ph_f) and math.isfinite(self.phase_ref):
                    self.phase_ref = wrap(s.ph_f - self.phase_shift_at_reversal)
                self.run = Run.TRACK
                self.reverse_step = ""
                self._reset_loops(s.tracking, s.speed_mode, s.a_f, self.stage.amplitude)

    def _watch_stall(self, s):
        """Stall while tracking: by encoder speed, or without it an unreachable amplitude at the floor."""
        p = self.cfg.protection
        speed, a_target, a_f = s.speed, s.a_target, s.a_f
        if math.isfinite(speed):
            # not turning the commanded way (held, or back-driven by an overload) while driven
            cond = (self.direction * speed < p.stall_speed_rad_s and s.setpoint >= 3.0 * p.stall_speed_rad_s
                    and self.stage.amplitude >= 0.5 * self.cfg.output.voltage_peak * s.derate)
        elif s.tracking is TrackingMode.AMPLITUDE_HOLD and math.isfinite(a_target) and math.isfinite(a_f):
            cond = self.at_floor and a_f < p.stall_amplitude_fraction * a_target
        else:
            cond = False
        if self.db_stall.update(cond, s.dt):
            self.latched |= BIT.STALL
            s.notes.append("stall detected: output off")
            self._stop()
            s.display = State.FAULT
            s.running = False

    def _output(self, s):
        """The output stage: amplitude, frequency and phase toward the targets, under the supply's limits."""
        fc, notes = self.cfg.frequency, s.notes
        if self.run is Run.OFF:
            self.stage.off()
            v_target = 0.0
        elif self.run is Run.IDLE:
            v_target = 0.0
        else:
            v_target = s.v_work
        self.stage.step(s.dt, v_target, self.f_cmd, self.direction * s.phase_mag, s.v_bus, s.i_max, s.floor,
                        fc.band_hz[1], jump=self.jump)
        if self.stage.saturated and self.run is not Run.OFF:
            s.warn_sat = True
            notes.append(f"output saturated at {self.stage.v_max:.1f} V peak (bus {s.v_bus:.1f} V)")
        else:
            s.warn_sat = False
        if self.stage.current_limited and self.run is not Run.OFF:
            notes.append(f"current limit: output folded back to {100 * self.stage.foldback:.0f} %")
        amp = self.stage.amplitude
        on = self.run is not Run.OFF and not (self.run is Run.IDLE and amp <= 0.0)
        if self.run is Run.IDLE and amp <= 0.0:
            self.stage.frequency = fc.start_hz
        s.amp_a = amp_a = 0.0 if (not on or self.faults.lost_phase == 0) else amp
        s.amp_b = amp_b = 0.0 if (not on or self.faults.lost_phase == 1) else amp
        self.applied = Applied(on, amp_a, amp_b, self.stage.frequency, self.stage.phase)

    def _status(self, s):
        """The Status record of this step (and what the diagnostics report)."""
        notes, display, derate, temperature = s.notes, s.display, s.derate, s.temperature
        if display is None:
            display = State.DERATED if self.run is Run.TRACK and derate < 1.0 else RUN_STATE[self.run]
        if self.target_unreached and self.run is Run.TRACK:
            notes.append("tracking target not reached above the floor")
        flags = self.latched | s.warn
        if s.shutdown:
            flags |= BIT.OVER_TEMPERATURE
        if self.run is Run.RECOVER or self.latched & BIT.PULLOUT:
            flags |= BIT.PULLOUT
        level = 2 if display is State.FAULT else (
            1 if (display is State.TIMEOUT or s.warn or s.warn_sat or self.stage.current_limited or notes) else 0)
        state_name = STATE_NAMES[display]
        names = fault_names(flags)
        message = state_name + (f" ({', '.join(names)})" if names else "")
        if notes:
            message += ": " + "; ".join(notes)
        running, m = s.running, s.m
        status = Status(
            t=s.t, state=int(display), state_name=state_name,
            tracking_mode=int(s.tracking), speed_mode=int(s.speed_mode),
            frequency=self.applied.frequency, amplitude_a=s.amp_a, amplitude_b=s.amp_b, phase_b=self.applied.phase_b,
            speed_setpoint=s.direction * s.setpoint, speed_measured=s.speed if self.encoder_enabled else NAN,
            sensor_amplitude_target=s.a_target if running else NAN,
            sensor_amplitude=m.sensor_amplitude if s.raw_ok else NAN,
            sensor_phase=m.sensor_phase if s.raw_ok else NAN,
            resonance_estimate=self.resonance.estimate(temperature, s.scale), frequency_floor=s.floor,
            supply_voltage=s.v_bus, supply_current=s.i_supply, motor_temperature=temperature,
            fault_flags=flags, active_faults=names, level=level, message=message, notes=notes,
            values={
                "sensor_amplitude_filtered": s.a_f, "sensor_phase_shift": s.phase_shift,
                "sensor_phase_shift_target": s.phase_target if running else NAN,
                "sensor_noise_std": s.sigma, "current_scatter": s.scatter,
                "resonance_source": self.resonance.source(temperature, s.scale),
                "resonance_fit_hz": self.resonance.fit_hz,
                "pullout_count": self.pullout_count, "derate": derate, "output_limit": self.stage.v_max,
                "saturated": s.warn_sat, "foldback": self.stage.foldback, "at_floor": self.at_floor,
                "lowest_stable_hz": self.lowest_stable_hz, "encoder": self.encoder_enabled,
            },
        )
        self.last_status = status
        return status

    def off(self, t, reason):
        """Output off without a feedback sample (the node's feedback-loss timeout); returns (Applied, Status)."""
        self._stop()
        self.applied = Applied(False, 0.0, 0.0, self.stage.frequency, self.stage.phase)
        last = self.last_status
        status = Status(
            t=t, state=int(State.FAULT), state_name=STATE_NAMES[State.FAULT],
            tracking_mode=last.tracking_mode if last else 0, speed_mode=last.speed_mode if last else 0,
            frequency=self.stage.frequency, amplitude_a=0.0, amplitude_b=0.0, phase_b=self.stage.phase,
            speed_setpoint=last.speed_setpoint if last else 0.0, speed_measured=NAN, sensor_amplitude_target=NAN,
            sensor_amplitude=NAN, sensor_phase=NAN,
            resonance_estimate=self.resonance.estimate(self.temperature, thermal_scale(self.cfg, self.temperature)),
            frequency_floor=last.frequency_floor if last else NAN,
            supply_voltage=last.supply_voltage if last else NAN, supply_current=0.0,
            motor_temperature=self.temperature, fault_flags=self.latched, active_faults=fault_names(self.latched),
            level=2, message=f"fault: {reason}", notes=[reason], values={},
        )
        self.last_status = status
        return self.applied, status
