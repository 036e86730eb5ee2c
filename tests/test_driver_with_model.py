"""The emulated driver against the motor model, in lockstep (docs/DESIGN.md, "Time and lockstep").

The behaviour runs on the in-process engine (twm_tools.engine.Session: the nodes' own ROS-free cores, in the
order the graph imposes; tests/test_engine_matches_graph.py shows it gives the graph's states bit for bit).
What only the wire can show runs on real twm_driver and twm_model nodes over FastDDS
(tests/driver_model_graph.py): the driver's wall-clock wait for a vanished upstream, and determinism across
processes. Every test uses the USR60 with the 0.115 in rotor (the rotor of the thesis's Figure 3.41), so one
operating-point map serves all.

Measured values that the README quotes are printed (pytest -s) and attached as user properties.
"""

import math
import statistics

import pytest
from driver_model_graph import Graph

from twm_msgs.msg import DriverCommand, DriverStatus, MotorState
from twm_msgs.srv import InjectFault
from twm_tools.engine import Session

pytestmark = [pytest.mark.timeout(1200)]

ROTOR = "0.115"
FIG_DURATION = 300.0  # s: the thesis opened the air valve at the five-minute mark
# rad/s: a constant speed input (the thesis does not give the knob position); as the shipped fig3_41 scenarios.
# Above ~17 rad/s (sensor amplitude > ~50 V) the model's rotor/contact dynamics oscillate at constant drive.
SPEED_INPUT = 12.0
AH = DriverCommand.TRACK_AMPLITUDE_HOLD
FIXED = DriverCommand.TRACK_FIXED_FREQUENCY


def _params(model=None, driver=None):
    return ({"rotor": ROTOR, "ambient_temperature": 22.0, "cooling": "natural", **(model or {})},
            {"rotor": ROTOR, **(driver or {})})


def make_session(model=None, driver=None):
    return Session(*_params(model, driver))


def make_graph(tmp_path, model=None, driver=None):
    model_params, driver_params = _params(model, driver)
    return Graph(model_params=model_params, driver_params=driver_params, log_dir=str(tmp_path))


@pytest.fixture
def graph_factory(tmp_path):
    """Sessions on the in-process engine: ``graph_factory(model=..., driver=...)``."""
    return make_session


@pytest.fixture
def wire_factory(tmp_path):
    """Real nodes over FastDDS, for what only the wire can show."""
    graphs = []

    def make(**kw):
        graphs.append(make_graph(tmp_path, **kw))
        return graphs[-1]

    yield make
    for g in graphs:
        g.close()


def window(series, t0, t1):
    return [s for s in series if t0 - 1e-9 <= s.t <= t1 + 1e-9]


def mean(series, t0, t1, value):
    return statistics.fmean(value(s) for s in window(series, t0, t1))


def one_second_means(series, t0, t1, value):
    out, t = [], t0
    while t + 1.0 <= t1 + 1e-9:
        out.append(mean(series, t, t + 1.0, value))
        t += 1.0
    return out


def first(series, predicate, t0=-math.inf):
    return next((s for s in series if s.t >= t0 - 1e-9 and predicate(s)), None)


def enable(graph, tracking=AH, speed=SPEED_INPUT, speed_mode=DriverCommand.SPEED_OPEN_LOOP, **kw):
    graph.set_command(enable=True, direction=1, speed_setpoint=speed, tracking_mode=tracking, speed_mode=speed_mode,
                      **kw)


# -- Figure 3.41: the uncooled warm-up, tracking against fixed frequency --------------------------------------


@pytest.fixture(scope="module")
def fig341_tracking():
    g = make_session()
    enable(g)
    g.run(FIG_DURATION)
    return g.series()


@pytest.fixture(scope="module")
def fig341_fixed(fig341_tracking):
    """The same motor and speed input on the open-loop rack: fixed at the tracking run's start-up frequency."""
    start = first(fig341_tracking, lambda s: s.status.state == DriverStatus.STATE_TRACKING)
    f0 = mean(fig341_tracking, start.t + 2.0, start.t + 3.0, lambda s: s.drive.frequency)
    g = make_session()
    enable(g, tracking=FIXED, fixed_frequency=f0)
    g.run(FIG_DURATION)
    return f0, g.series()


def fig341_summary(series, t_start):
    """Start (10 s after t_start) and end (last 10 s) means of what Figure 3.41 shows, plus the sensor amplitude."""
    t_end = series[-1].t
    a, b = (t_start, t_start + 10.0), (t_end - 10.0, t_end)
    out = {}
    for name, value in (("temperature", lambda s: s.state.stator_temperature),
                        ("frequency", lambda s: s.drive.frequency),
                        ("resonance", lambda s: s.state.stator_resonance),
                        ("sensor", lambda s: s.feedback.sensor_amplitude),
                        ("speed", lambda s: s.state.speed),
                        ("input_power", lambda s: s.feedback.input_power)):
        out[name] = (mean(series, *a, value), mean(series, *b, value))
    out["temperature"] = (series[0].state.stator_temperature, out["temperature"][1])
    return out


def test_fig3_41_warm_up_tracking_against_fixed_frequency(fig341_tracking, fig341_fixed, record_property):
    start = first(fig341_tracking, lambda s: s.status.state == DriverStatus.STATE_TRACKING).t + 2.0
    f0, fixed = fig341_fixed
    trk = fig341_summary(fig341_tracking, start)
    fix = fig341_summary(fixed, start)
    lines = [f"Figure 3.41 (USR60, {ROTOR} in rotor, uncooled, 22 degC ambient, speed input {SPEED_INPUT} rad/s, "
             f"{FIG_DURATION:.0f} s; start = means over t = {start:.1f}..{start + 10:.1f} s, end = last 10 s)"]
    for name, unit in (("temperature", "degC"), ("frequency", "Hz"), ("resonance", "Hz"), ("sensor", "V"),
                       ("speed", "rad/s"), ("input_power", "W")):
        for label, d in (("tracking", trk), ("fixed", fix)):
            a, b = d[name]
            rel = f" ({100 * (b - a) / a:+.1f} %)" if name in ("sensor", "speed", "input_power") else ""
            lines.append(f"  {name:12s} {label:8s} {a:10.2f} -> {b:10.2f} {unit:5s} change {b - a:+9.2f}{rel}")
            record_property(f"fig341_{label}_{name}", f"{a:.4g} -> {b:.4g}")
    print("\n".join(lines))

    # both runs heat up ("nearly linear temperature rise ... no sign of stabilizing")
    for d in (trk, fix):
        assert d["temperature"][1] - d["temperature"][0] > 5.0
    late = mean(fig341_tracking, FIG_DURATION - 60, FIG_DURATION, lambda s: s.state.stator_temperature)
    mid = mean(fig341_tracking, FIG_DURATION / 2 - 30, FIG_DURATION / 2 + 30, lambda s: s.state.stator_temperature)
    assert late - mid > 1.0  # still rising in the last minutes
    # "matched by a similar fall in drive frequency": tracking follows the falling resonance, the rack does not
    assert trk["resonance"][1] < trk["resonance"][0] - 50.0
    assert trk["frequency"][1] - trk["frequency"][0] < 0.5 * (trk["resonance"][1] - trk["resonance"][0])
    assert all(s.drive.frequency == pytest.approx(f0) for s in window(fixed, start, FIG_DURATION))
    # tracking holds the sensor amplitude (1 s means) within 2 %; fixed frequency lets it fall
    target = fig341_tracking[-1].status.sensor_amplitude_target
    held = one_second_means(fig341_tracking, start, FIG_DURATION, lambda s: s.feedback.sensor_amplitude)
    worst = max(abs(m / target - 1.0) for m in held)
    record_property("fig341_sensor_hold_worst", f"{100 * worst:.2f} %")
    print(f"  sensor amplitude 1-s means within {100 * worst:.2f} % of the target {target:.2f} V (tracking)")
    assert worst < 0.02
    assert fix["sensor"][1] < 0.95 * fix["sensor"][0]
    # "even with frequency tracking, motor speed took a significant hit", but less than without
    drop_trk = trk["speed"][0] - trk["speed"][1]
    drop_fix = fix["speed"][0] - fix["speed"][1]
    assert 0.0 < drop_trk < drop_fix
    # neither run pulled out or faulted
    for series in (fig341_tracking, fixed):
        assert not any(s.status.state in (DriverStatus.STATE_PULLOUT_RECOVERY, DriverStatus.STATE_FAULT)
                       for s in series)


def test_startup_sweep_reaches_the_target_without_pullout(fig341_tracking):
    series = fig341_tracking
    assert series[0].drive.frequency == 44000.0
    sweep = [s for s in series if s.status.state == DriverStatus.STATE_SWEEPING]
    assert sweep and sweep[0].drive.frequency == 44000.0
    freqs = [s.drive.frequency for s in sweep]
    assert all(b <= a + 1e-9 for a, b in zip(freqs, freqs[1:], strict=False))  # down only
    assert all(a - b <= 2000.0 * 0.01 + 1e-6 for a, b in zip(freqs, freqs[1:], strict=False))  # at the sweep rate
    tracking = first(series, lambda s: s.status.state == DriverStatus.STATE_TRACKING)
    assert tracking is not None and tracking.t < 5.0
    target = tracking.status.sensor_amplitude_target
    assert tracking.feedback.sensor_amplitude == pytest.approx(target, rel=0.05)
    assert tracking.drive.frequency > tracking.status.frequency_floor
    assert mean(series, tracking.t + 1.0, tracking.t + 2.0, lambda s: s.feedback.sensor_amplitude) == pytest.approx(
        target, rel=0.02)
    assert not any(s.status.fault_flags for s in series)
    assert min(s.drive.frequency for s in series) > 40500.0 * (1 + 4e-4 * 8)  # never below the squeal floor


# -- reversal ------------------------------------------------------------------------------------------------


def test_reversal_ramps_through_zero_speed(graph_factory):
    g = graph_factory(driver={"encoder": True})
    enable(g)
    g.run(8.0)
    g.set_command(direction=-1)
    g.run(18.0)
    series = g.series()
    before = mean(series, 6.0, 8.0, lambda s: s.state.speed)
    rev = [s for s in series if s.status.state == DriverStatus.STATE_REVERSING]
    assert rev and rev[0].t == pytest.approx(8.0, abs=0.02)
    flip = first(series, lambda s: s.drive.phase_b < 0)
    assert flip.drive.amplitude_a == 0.0 and flip.drive.amplitude_b == 0.0  # phase flipped at zero output
    restart = first(series, lambda s: s.drive.amplitude_a > 0.0, flip.t)
    assert abs(window(series, restart.t - 0.011, restart.t)[0].state.speed) < 1.0  # from (near) rest
    assert all(abs(s.drive.frequency - rev[0].drive.frequency) < 1.0 for s in rev)  # frequency held
    after = mean(series, 16.0, 18.0, lambda s: s.state.speed)
    assert before > 0.5 * SPEED_INPUT and after == pytest.approx(-before, rel=0.1)  # running, then mirrored
    assert series[-1].status.state == DriverStatus.STATE_TRACKING
    assert series[-1].drive.phase_b == pytest.approx(-math.pi / 2)
    assert not any(s.status.state == DriverStatus.STATE_PULLOUT_RECOVERY for s in series)


# -- faults --------------------------------------------------------------------------------------------------


def inject(fault, active=True, magnitude=0.0):
    return lambda g: g.inject_fault(fault, active, magnitude)


def test_sensor_disconnected_faults_instead_of_chasing_the_frequency(graph_factory):
    g = graph_factory()
    enable(g)
    g.run(14.0, actions=[(6.0, inject(InjectFault.Request.SENSOR_DISCONNECTED)),
                         (8.0, inject(InjectFault.Request.SENSOR_DISCONNECTED, False))])
    series = g.series()
    f_before = window(series, 5.99, 6.0)[-1].drive.frequency
    fault = first(series, lambda s: s.status.state == DriverStatus.STATE_FAULT, 6.0)
    assert fault.t - 6.0 <= 0.2
    assert fault.status.fault_flags & DriverStatus.FAULT_SENSOR_DISCONNECTED
    assert "sensor_disconnected" in fault.status.active_faults
    assert min(s.drive.frequency for s in window(series, 6.0, fault.t)) >= f_before - 50.0
    off = window(series, fault.t + 0.1, 7.99)
    assert all(not s.drive.enable for s in off)
    assert off[-1].state.solver_status == MotorState.SOLVER_UNPOWERED  # the motor sees the output off
    assert not any(s.status.state == DriverStatus.STATE_PULLOUT_RECOVERY for s in series)
    # reconnected: re-sweep and track again
    assert first(series, lambda s: s.status.state == DriverStatus.STATE_SWEEPING, 8.0) is not None
    assert series[-1].status.state == DriverStatus.STATE_TRACKING


def test_sensor_noise_is_flagged_and_tracking_stays_stable(graph_factory):
    g = graph_factory()
    enable(g)
    g.run(20.0, actions=[(6.0, inject(InjectFault.Request.SENSOR_NOISY, True, 3.0))])
    series = g.series()
    flagged = first(series, lambda s: s.status.fault_flags & DriverStatus.FAULT_SENSOR_NOISY, 6.0)
    assert flagged is not None and flagged.t < 9.0
    assert all(s.status.state == DriverStatus.STATE_TRACKING for s in window(series, 6.0, 20.0))
    target = series[-1].status.sensor_amplitude_target
    held = one_second_means(series, 8.0, 20.0, lambda s: s.feedback.sensor_amplitude)  # the true amplitude
    assert max(abs(m / target - 1.0) for m in held) < 0.05
    assert max(abs(s.status.sensor_amplitude - s.feedback.sensor_amplitude) for s in window(series, 8, 20)) > 2.0


def test_supply_sag_limits_the_output_and_is_reported(graph_factory):
    g = graph_factory()
    enable(g)
    g.run(14.0, actions=[(6.0, inject(InjectFault.Request.SUPPLY_SAG, True, 0.3))])
    series = g.series()
    before, after = window(series, 5.9, 5.99)[-1], series[-1]
    assert before.status.supply_voltage > 23.0 and after.status.supply_voltage < 0.72 * 24.0
    assert after.drive.amplitude_a <= 6.9 * after.status.supply_voltage + 1e-6
    assert after.drive.amplitude_a < 0.8 * before.drive.amplitude_a
    assert after.status.fault_flags & DriverStatus.FAULT_SUPPLY_SAG and "supply_sag" in after.status.active_faults
    assert after.status.state == DriverStatus.STATE_TRACKING
    # the amplitude hold compensates the lower drive by going closer to resonance
    assert after.drive.frequency < before.drive.frequency - 20.0
    target = after.status.sensor_amplitude_target
    held = one_second_means(series, 10.0, 14.0, lambda s: s.feedback.sensor_amplitude)
    assert max(abs(m / target - 1.0) for m in held) < 0.02


def test_phase_lost_gives_a_standing_wave_and_is_detected(graph_factory):
    g = graph_factory()
    enable(g)
    g.run(7.0, actions=[(6.0, inject(InjectFault.Request.PHASE_LOST, True, 1.0))])
    series = g.series()
    fault = first(series, lambda s: s.status.state == DriverStatus.STATE_FAULT, 6.0)
    assert fault.t - 6.0 <= 0.2
    assert fault.status.fault_flags & DriverStatus.FAULT_PHASE_LOST
    lost = window(series, 6.0, fault.t - 0.01)
    assert lost and all(s.drive.amplitude_b == 0.0 and s.drive.amplitude_a > 0.0 for s in lost)
    assert max(s.state.standing_wave_ratio for s in lost) > 0.5  # one phase only: a standing wave
    assert all(not s.drive.enable for s in window(series, fault.t, 7.0))


def test_amplifier_fault_latches_until_cleared(graph_factory):
    g = graph_factory()
    enable(g)
    g.run(15.0, actions=[(6.0, inject(InjectFault.Request.AMPLIFIER_FAULT)),
                         (7.0, lambda g: g.set_command(enable=False)),
                         (7.5, lambda g: g.set_command(enable=True)),
                         (8.5, inject(InjectFault.Request.AMPLIFIER_FAULT, False))])
    series = g.series()
    assert all(s.status.state == DriverStatus.STATE_FAULT and not s.drive.enable
               for s in window(series, 6.0, 6.99))
    assert all(s.status.state == DriverStatus.STATE_FAULT for s in window(series, 7.5, 8.49))  # re-enable: no
    assert all(s.status.fault_flags & DriverStatus.FAULT_AMPLIFIER for s in window(series, 7.5, 8.49))
    assert first(series, lambda s: s.status.state == DriverStatus.STATE_SWEEPING, 8.5).t < 8.6
    assert series[-1].status.state == DriverStatus.STATE_TRACKING


# -- protections ---------------------------------------------------------------------------------------------


def test_over_temperature_derates_then_shuts_down_and_restarts(graph_factory):
    g = graph_factory(model={"ambient_temperature": 57.5},
                      driver={"protection.temperature_warn_c": 57.8, "protection.temperature_limit_c": 58.6,
                              "protection.temperature_hysteresis_k": 0.3})
    enable(g)
    g.run(90.0)
    series = g.series()
    derated = first(series, lambda s: s.status.state == DriverStatus.STATE_DERATED)
    assert derated is not None and derated.status.motor_temperature > 57.8
    assert derated.status.fault_flags & DriverStatus.FAULT_OVER_TEMPERATURE
    full = first(series, lambda s: s.status.state == DriverStatus.STATE_TRACKING).status.sensor_amplitude_target
    assert derated.status.sensor_amplitude_target < full
    shut = first(series, lambda s: s.status.state == DriverStatus.STATE_FAULT)
    assert shut is not None and shut.status.motor_temperature >= 58.6
    assert "over_temperature" in shut.status.active_faults
    restart = first(series, lambda s: s.status.state == DriverStatus.STATE_SWEEPING, shut.t)
    assert restart is not None and restart.status.motor_temperature < 58.6 - 0.3
    assert all(s.status.state == DriverStatus.STATE_FAULT and not s.drive.enable
               for s in window(series, shut.t, restart.t - 0.01))
    # the thermistor input is the model's temperature topic (the stator hub sensor)
    assert derated.status.motor_temperature == pytest.approx(
        window(series, derated.t - 0.011, derated.t)[0].state.stator_temperature, abs=0.05)


@pytest.mark.ros
def test_command_timeout_when_the_upstream_stops(wire_factory):
    """Only the wire: the driver gives up waiting for its upstream after a wall-clock timeout."""
    g = wire_factory()
    enable(g)
    g.run(6.0)
    # a short wall-clock wait only from here (set between two ticks): a busy machine's slow start must not
    # count as the upstream going away
    g.set_driver_parameters(command_sync_timeout=0.5)
    g.run(8.0, publish=False)  # the upstream is gone: the driver stops waiting for it after 0.5 s (wall)
    # Without the upstream the two nodes run as fast as they can and this process may miss some of their
    # messages (KEEP_LAST queues): judge every status it did see, not the first one it saw.
    statuses = [s for _, s in sorted(g.samples.items()) if s.status is not None and s.t > 6.0 - 1e-9]
    timed_out = [s for s in statuses if s.status.state == DriverStatus.STATE_TIMEOUT]
    assert timed_out and timed_out[0].t >= 6.5 - 0.03  # not before the timeout
    assert all(s.status.state == DriverStatus.STATE_TIMEOUT for s in statuses if s.t >= 6.5 + 0.03)  # nor after
    assert all(not s.drive.enable for s in g.series(6.5 + 0.03, 8.0))
    assert g.series(7.9, 8.0)[-1].state.solver_status == MotorState.SOLVER_UNPOWERED


# -- speed loop -------------------------------------------------------------------------------------------------


def test_speed_loop_step_response(graph_factory, record_property):
    g = graph_factory(driver={"encoder": True})
    v1, v2 = 6.0, 12.0
    enable(g, speed=v1, speed_mode=DriverCommand.SPEED_VIA_FREQUENCY)
    g.run(8.0)
    g.set_command(speed_setpoint=v2)
    g.run(14.0)
    series = g.series()
    step = window(series, 8.0, 14.0)
    v0 = mean(series, 7.0, 8.0, lambda s: s.state.speed)
    assert v0 == pytest.approx(v1, rel=0.03)
    lo, hi = v0 + 0.1 * (v2 - v0), v0 + 0.9 * (v2 - v0)
    t10 = first(step, lambda s: s.state.speed >= lo).t
    t90 = first(step, lambda s: s.state.speed >= hi).t
    peak = max(s.state.speed for s in step)
    overshoot = max(0.0, (peak - v2) / (v2 - v0))
    settled = next(s.t for s in reversed(step) if abs(s.state.speed - v2) > 0.05 * v2) - 8.0
    final = mean(series, 12.0, 14.0, lambda s: s.state.speed)
    print(f"speed loop (via frequency) step {v0:.2f} -> {v2} rad/s: rise time 10-90 % {t90 - t10:.2f} s, "
          f"overshoot {100 * overshoot:.1f} %, settling (5 %) {settled:.2f} s, final {final:.2f} rad/s")
    record_property("speed_step_rise_time_s", f"{t90 - t10:.3f}")
    record_property("speed_step_overshoot_pct", f"{100 * overshoot:.1f}")
    assert t90 - t10 < 2.0
    assert overshoot < 0.25
    assert final == pytest.approx(v2, rel=0.03)
    assert all(s.status.speed_mode == DriverCommand.SPEED_VIA_FREQUENCY for s in step)
    assert all(s.drive.frequency >= s.status.frequency_floor - 1e-6 for s in step)


# -- determinism -----------------------------------------------------------------------------------------------


@pytest.mark.ros
def test_same_inputs_same_drive_commands(wire_factory):
    """Only the wire: two runs of separate processes over DDS, whatever the timing, step alike."""
    def once():
        g = wire_factory()
        enable(g)
        g.run(4.0)
        g.close()  # one graph at a time on this domain
        return {s.t: (s.drive.frequency, s.drive.amplitude_a, s.drive.phase_b, s.feedback.sensor_amplitude)
                for s in g.series()}

    a, b = once(), once()
    common = sorted(set(a) & set(b))  # this process may miss a graph's first messages (discovery)
    assert len(common) > 390 and common[0] <= 0.05
    assert [a[t] for t in common] == [b[t] for t in common]


# -- fidelity regressions: loads, restarts, squeal, false alarms ----------------------------------------------

#: The dynamometer's inertia on the shaft of scripts/calibrate_driver.py's bench [kg m^2].
BENCH_INERTIA = 1e-5


def state_codes():
    """DriverStatus's state constants: name in lower case -> value."""
    return {n.removeprefix("STATE_").lower(): getattr(DriverStatus, n) for n in dir(DriverStatus) if n.startswith("STATE_")}


@pytest.mark.parametrize("load", [0.3, 0.5])
def test_a_load_the_drive_cannot_carry_stops_the_rotor_instead_of_running_it_away(load):
    """10 rad/s, then a constant load below the friction torque (0.7 N m) that the drive at that speed cannot
    carry: the contact instability near stall (the backward wave) sets in; the motor stalls or is back-driven
    slowly, or the driver stops it (the stator vibrating beyond its drive), and unpowered the shaft is held.
    It used to run away unpowered: -41,550 rad/s and a stator at 32,120 degC within 3 s."""
    g = Session({"rotor": "nom", "ambient_temperature": 22.0}, {"rotor": "nom"})
    enable(g, speed=10.0)
    g.run(6.0, actions=[(3.0, lambda g: g.set_load(constant_torque=load))])
    series = g.series()
    end = window(series, 5.5, 6.0)
    assert all(abs(s.state.speed) < 5.0 for s in end)  # stalled, creeping back, or held
    assert max(s.state.stator_temperature for s in series) < series[0].state.stator_temperature + 1.0
    if any(s.status.state == DriverStatus.STATE_FAULT for s in series):
        assert all(s.state.speed == 0.0 for s in end)  # switched off: held by static friction
    print(f"  load {load} N m: speed {min(s.state.speed for s in series):.1f} .. {series[-1].state.speed:.2f} rad/s, "
          f"faults {sorted({f for s in series for f in s.status.active_faults})}")


def test_starting_in_the_other_direction_after_a_disable_tracks_every_time(graph_factory):
    """Run one way, disable, enable the other way, five times: every start tracks without a fault (the phase
    used to slew through zero with the output rising: a standing wave, a false sensor_disconnected)."""
    g = graph_factory()
    t, direction = 0.0, 1
    for _ in range(5):
        g.set_command(enable=True, direction=direction, speed_setpoint=8.0, tracking_mode=AH,
                      speed_mode=DriverCommand.SPEED_OPEN_LOOP)
        g.run(t + 4.0)
        g.set_command(enable=False)
        g.run(t + 4.5)
        window_ = g.series(t, t + 4.0)
        assert window_[-1].status.state == DriverStatus.STATE_TRACKING
        assert window_[-1].state.speed * direction > 1.0
        assert not any(s.status.fault_flags for s in window_)
        t, direction = t + 4.5, -direction


def test_every_state_reported_is_defined_in_driver_status(graph_factory):
    """Idle (a zero setpoint) is DriverStatus.STATE_IDLE; every (state, state_name) pair is a constant's."""
    g = graph_factory()
    enable(g, speed=8.0)
    g.run(8.0, actions=[(4.0, lambda g: g.set_command(speed_setpoint=0.0)),
                        (6.0, lambda g: g.set_command(enable=False))])
    series = g.series()
    codes = state_codes()
    assert all(codes.get(s.status.state_name) == s.status.state for s in series)
    assert window(series, 5.0, 5.9)[-1].status.state == DriverStatus.STATE_IDLE


def test_a_bare_rotor_near_no_load_settles_without_alarms():
    """The USR60's bare rotor at no load near 20 rad/s settles under the driver (the demo's speed used to
    chatter 20-24 rad/s with input power -2..12 W and sensor_noisy, on a contact model whose operating point
    there was unstable): no contact instability flagged, no sensor_noisy, a steady speed."""
    g = Session({"rotor": "nom", "ambient_temperature": 22.0}, {"rotor": "nom"})
    enable(g, speed=20.0)
    g.run(8.0)
    series = g.series()
    notes = [d["message"] for _, d in g.diagnostics if d["name"].startswith("twm_driver")]
    assert not any("contact instability" in m for m in notes)
    assert not any(s.status.fault_flags & DriverStatus.FAULT_SENSOR_NOISY for s in series)
    late = [s.state.speed for s in window(series, 7.0, 8.0)]
    assert (max(late) - min(late)) < 0.005 * statistics.fmean(late)
    assert all(s.feedback.input_power >= 0.0 for s in series)


def test_speed_steps_with_the_bench_inertia_settle_without_false_alarms():
    """The demo's speed steps with the bench's inertia on the shaft: every speed settles (ripple below 0.5 %)
    and nothing is flagged: no sensor_noisy without noise, no squeal."""
    g = Session({"rotor": "nom", "ambient_temperature": 22.0, "load_inertia": BENCH_INERTIA}, {"rotor": "nom"})
    enable(g, speed=8.0)
    steps = [(4.0, 15.0), (7.0, 20.0), (10.0, 25.0), (13.0, 5.0), (16.0, 30.0)]
    g.run(19.0, actions=[(t, lambda g, v=v: g.set_command(speed_setpoint=v)) for t, v in steps])
    series = g.series()
    assert not any(s.status.fault_flags for s in series)
    assert not any("contact instability" in d["message"] for _, d in g.diagnostics)
    for t, _ in steps:
        late = [s.state.speed for s in window(series, t - 0.5, t - 0.01)]
        assert (max(late) - min(late)) < 0.005 * statistics.fmean(late), t


def test_the_model_reports_no_command_timeout_while_the_driver_sends_disabled_commands(graph_factory):
    g = graph_factory()
    enable(g, speed=8.0)
    g.run(8.0, actions=[(3.0, lambda g: g.set_command(enable=False))])
    model = [d["message"] for t, d in g.diagnostics if d["name"].startswith("twm_model") and t > 3.0]
    assert model and not any("timed out" in m for m in model)
