"""The pure driver logic (twm_driver_emu.driver) against a unit-test double of the motor.

The double (driver_plant_double.py) is an analytic stand-in, not the product's model; the real-node tests
with the twm_model node are in tests/test_driver_with_model.py.
"""

import dataclasses
import math

import numpy as np
import pytest
from driver_plant_double import PlantDouble, run

from twm_driver_emu.driver import (
    FAULT_NAMES,
    STATE_NAMES,
    Command,
    Driver,
    Fault,
    Feedback,
    Injection,
    SpeedMode,
    State,
    TrackingMode,
    available_presets,
    fault_names,
    load_config,
)
from twm_driver_emu.driver.constants import interface_constants
from twm_driver_emu.driver.output_stage import OutputStage
from twm_driver_emu.driver.signals import PI, DecayingPeak, Encoder, clamp, rate_limit, wrap

CFG = load_config("usr60")
SPEED = 20.0  # rad/s: a mid-range setpoint, well above the floor on the test double


def command(**kw):
    base = dict(t=0.0, enable=True, direction=1, speed_setpoint=SPEED)
    base.update(kw)
    return Command(**base)


def start(seconds=5.0, cfg=CFG, plant=None, cmd=None, **driver_kw):
    driver = Driver(cfg, **driver_kw)
    plant = plant or PlantDouble(k_hz=800.0)
    cmd = cmd or command()
    log = run(driver, plant, seconds, cmd)
    return driver, plant, cmd, log


def states(log):
    return [s.state for _, s, _ in log]


# -- configuration --------------------------------------------------------------------------------------------


@pytest.mark.parametrize("preset", ["usr60", "mock_shinsei", "one_sided", "two_sided"])
def test_every_preset_has_a_valid_configuration(preset):
    assert preset in available_presets()
    cfg = load_config(preset)
    lo, hi = cfg.frequency.band_hz
    assert lo < cfg.frequency.start_hz <= hi
    assert cfg.output.voltage_peak <= cfg.output.voltage_limit_peak
    assert cfg.rotor in cfg.rotors


def test_usr60_output_is_the_measured_shinsei_level_and_floors_are_the_thesis_values():
    assert CFG.output.rated_voltage_rms == 100.0
    assert 1.05 <= CFG.output.voltage_peak / (100.0 * math.sqrt(2)) <= 1.10  # 5-10 % above rated (4.1)
    assert load_config("usr60", rotor="nom").lowest_stable_hz == 40600.0
    assert load_config("usr60", rotor="0.115").lowest_stable_hz == 40500.0
    assert load_config("usr60", rotor="0.105").lowest_stable_hz == 40100.0


def test_overrides_by_dotted_name_and_unknown_keys_are_refused():
    cfg = CFG.with_overrides({"tracking.amplitude_gain_hz_per_s": 1234, "frequency.band_hz": [38000, 46000]})
    assert cfg.tracking.amplitude_gain_hz_per_s == 1234.0
    assert cfg.frequency.band_hz == (38000.0, 46000.0)
    assert CFG.tracking.amplitude_gain_hz_per_s != 1234.0  # the original is unchanged
    assert set(cfg.flat()) == set(CFG.flat())
    with pytest.raises(ValueError, match=r"tracking.no_such_gain: unknown \(did you mean"):
        CFG.with_overrides({"tracking.no_such_gain": 1.0})
    with pytest.raises(ValueError):
        CFG.with_overrides({"frequency.start_hz": 50000.0})  # outside the band
    with pytest.raises(ValueError, match=r"rotor = '0.2': preset usr60 has the rotors nom, 0.095"):
        load_config("usr60", rotor="0.2")


# -- codes ----------------------------------------------------------------------------------------------------


def test_codes_are_the_twm_msgs_constants_and_name_what_users_see():
    # state_name and active_faults as the package README documents them
    assert [(s.value, STATE_NAMES[s]) for s in State] == list(enumerate(
        ["disabled", "sweeping", "tracking", "reversing", "pullout_recovery", "derated", "fault", "timeout", "idle"]))
    assert [(int(f), name) for f, name in FAULT_NAMES.items()] == [
        (1, "sensor_disconnected"), (2, "sensor_noisy"), (4, "supply_sag"), (8, "phase_lost"), (16, "amplifier"),
        (32, "over_temperature"), (64, "stall"), (128, "pullout")]
    assert fault_names(Fault.STALL | Fault.SENSOR_DISCONNECTED) == ["sensor_disconnected", "stall"]
    assert fault_names(0) == []
    assert [m.name for m in TrackingMode] == ["AMPLITUDE_HOLD", "PHASE_LOCK", "FIXED_FREQUENCY"]
    assert [m.name for m in SpeedMode] == ["OPEN_LOOP", "VIA_FREQUENCY", "VIA_PHASE", "VIA_AMPLITUDE"]
    status = interface_constants("msg/DriverStatus.msg")
    assert {f"STATE_{s.name}": s.value for s in State}.items() <= status.items()
    assert interface_constants("srv/InjectFault.srv") == {i.name: i.value for i in Injection}  # the request's only


# -- signal blocks --------------------------------------------------------------------------------------------


def test_encoder_quantises_and_differentiates_position():
    enc = Encoder(100000, 0.0)
    for k in range(11):
        enc.update(0.01 * k, 2.0 * 0.01 * k)
    assert enc.speed == pytest.approx(2.0, rel=0.05)
    assert math.isnan(Encoder(1000, 0.0).update(0.0, 1.0))  # one sample: no speed yet


def test_pi_is_bumpless_and_does_not_wind_up():
    pi = PI(1.0, 10.0, 0.0, 5.0)
    pi.reset(3.0)
    assert pi.update(0.0, 0.01) == 3.0
    for _ in range(1000):
        assert pi.update(100.0, 0.01) == 5.0
    assert pi.integral <= 5.0
    assert pi.update(-1.0, 0.01) < 5.0  # comes off the limit at once


def test_decaying_peak_is_the_largest_sample_within_its_window_whatever_the_order():
    # against the plain definition: samples in time order, late ones, repeated stamps and values, NaN, inf
    rng = np.random.default_rng(1)
    peak = DecayingPeak(0.05)
    kept = []
    for k in range(5000):
        late = k % 400 > 300 and rng.random() < 0.3
        t = 0.01 * k + (rng.choice([-0.04, -0.02, -0.01, 0.0, math.nan, math.inf]) if late else 0.0)
        value = rng.choice([rng.integers(0, 4) / 4.0, 1.0 - 1e-4 * k, math.nan])
        if math.isfinite(value):
            kept = [s for s in kept if s[0] >= t - 0.05 and s[1] > value] + [(t, value, k)]
        peak.add(t, value, k)
        assert list(peak.samples) == kept
        if k % 3:  # the driver asks for the peak after each sample; others may not
            kept = [s for s in kept if s[0] >= t - 0.05]
            assert peak.peak(t) == (kept[0] if kept else None)
            assert list(peak.samples) == kept


def test_clamp_and_rate_limit_are_min_max_in_every_case():
    values = [-1.0, -0.0, 0.0, 0.5, 2.0, math.nan, math.inf, -math.inf]
    for x in values:
        for lo in values:
            for hi in values:
                assert repr(clamp(x, lo, hi)) == repr(min(max(x, lo), hi))
                assert repr(rate_limit(x, lo, hi, 0.1)) == repr(min(max(lo, x - hi * 0.1), x + hi * 0.1))


def test_wrap():
    assert wrap(math.pi) == pytest.approx(math.pi)
    assert wrap(-math.pi) == pytest.approx(math.pi)
    assert wrap(3 * math.pi / 2) == pytest.approx(-math.pi / 2)


# -- start-up and amplitude hold --------------------------------------------------------------------------------


def test_startup_sweeps_down_from_the_start_frequency_and_holds_the_amplitude_target():
    driver, plant, _, log = start(6.0)
    freqs = [o.frequency for o, _, _ in log]
    assert freqs[0] == CFG.frequency.start_hz
    sweep = [o.frequency for o, s, _ in log if s.state == State.SWEEPING]
    steps = [b - a for a, b in zip(sweep, sweep[1:], strict=False)]
    assert max(steps) <= 1e-9  # only down
    assert min(steps) >= -CFG.frequency.sweep_rate_hz_per_s * 0.01 - 1e-6  # at most the sweep rate
    assert State.TRACKING in states(log)
    assert states(log).index(State.TRACKING) > states(log).index(State.SWEEPING)
    _, status, snap = log[-1]
    assert status.state == State.TRACKING
    assert snap["amplitude"] == pytest.approx(status.sensor_amplitude_target, rel=0.02)
    assert not any(p["collapsed"] for _, _, p in log)
    assert driver.pullout_count == 0
    assert status.frequency > status.frequency_floor
    assert status.phase_b == pytest.approx(math.pi / 2)
    assert status.amplitude_a == status.amplitude_b == CFG.output.voltage_peak


def test_amplitude_hold_follows_the_falling_resonance_where_fixed_frequency_does_not():
    driver, plant, cmd, _ = start(5.0)
    f0 = driver.applied.frequency
    log = run(driver, plant, 60.0, cmd, heat=0.3)  # +18 K in a minute
    amps = [p["amplitude"] for _, _, p in log]
    target = log[-1][1].sensor_amplitude_target
    assert max(abs(a / target - 1.0) for a in amps) < 0.02
    drift = log[-1][0].frequency - f0
    resonance_drift = log[-1][2]["resonance"] - log[0][2]["resonance"]
    assert drift < 0.5 * resonance_drift < 0  # tracked down by at least half the resonance shift

    fixed_cmd = command(tracking_mode=TrackingMode.FIXED_FREQUENCY, fixed_frequency=f0)
    fixed = Driver(CFG)
    fplant = PlantDouble(k_hz=800.0)
    run(fixed, fplant, 5.0, fixed_cmd)
    a0 = fplant.amplitude
    run(fixed, fplant, 60.0, fixed_cmd, heat=0.3)
    assert fixed.applied.frequency == pytest.approx(f0)
    assert fplant.amplitude < 0.9 * a0  # open loop: the amplitude falls with the resonance


def test_the_speed_input_sets_the_amplitude_target_through_the_calibration():
    _, plant_lo, _, log_lo = start(6.0, cmd=command(speed_setpoint=10.0))
    _, plant_hi, _, log_hi = start(6.0, cmd=command(speed_setpoint=20.0))
    t = CFG.tracking
    expected = [float(np.interp(v, t.calibration_speed_rad_s, t.calibration_sensor_v))
                for v in (10.0, 20.0)]
    assert log_lo[-1][1].sensor_amplitude_target == pytest.approx(expected[0])
    assert log_hi[-1][1].sensor_amplitude_target == pytest.approx(expected[1])
    assert log_hi[-1][0].frequency < log_lo[-1][0].frequency
    assert plant_hi.speed > plant_lo.speed


def test_zero_setpoint_idles_the_output_and_a_new_setpoint_resweeps():
    driver, plant, cmd, _ = start(5.0)
    log = run(driver, plant, 1.0, dataclasses.replace(cmd, speed_setpoint=0.0))
    assert log[-1][1].state == State.IDLE and log[-1][1].state_name == "idle"
    assert not log[-1][0].enable
    log = run(driver, plant, 0.2, cmd)
    assert log[0][1].state == State.SWEEPING and log[0][0].frequency == CFG.frequency.start_hz


def test_phase_lock_holds_the_calibrated_phase_shift():
    cmd = command(tracking_mode=TrackingMode.PHASE_LOCK, speed_setpoint=10.0)
    driver, plant, _, log = start(8.0, cmd=cmd)
    status = log[-1][1]
    t = CFG.tracking
    target = float(np.interp(10.0, t.calibration_speed_rad_s, t.calibration_phase_shift_rad))
    assert status.values["sensor_phase_shift_target"] == pytest.approx(target)
    assert status.state == State.TRACKING and not status.values["at_floor"]
    assert status.values["sensor_phase_shift"] == pytest.approx(target, abs=0.005)
    assert math.isnan(status.sensor_amplitude_target)
    assert status.amplitude_a == CFG.output.voltage_peak
    assert driver.pullout_count == 0


def test_fixed_frequency_sweeps_down_to_the_commanded_frequency():
    cmd = command(tracking_mode=TrackingMode.FIXED_FREQUENCY, fixed_frequency=41500.0)
    _, _, _, log = start(4.0, cmd=cmd)
    assert log[0][0].frequency == CFG.frequency.start_hz
    assert log[-1][0].frequency == pytest.approx(41500.0)
    assert log[-1][1].state == State.TRACKING
    assert math.isnan(log[-1][1].sensor_amplitude_target)  # no amplitude target in this mode


def test_tracking_modes_switch_at_run_time_without_a_jump():
    driver, plant, cmd, _ = start(5.0)
    f0 = driver.applied.frequency
    log = run(driver, plant, 0.5, dataclasses.replace(cmd, tracking_mode=TrackingMode.FIXED_FREQUENCY,
                                                        fixed_frequency=f0 + 200.0))
    steps = [abs(b[0].frequency - a[0].frequency) for a, b in zip(log, log[1:], strict=False)]
    assert max(steps) <= CFG.frequency.slew_hz_per_s * 0.01 + 1e-6
    assert log[-1][0].frequency == pytest.approx(f0 + 200.0)
    log = run(driver, plant, 3.0, cmd)
    assert log[-1][2]["amplitude"] == pytest.approx(log[-1][1].sensor_amplitude_target, rel=0.02)


def test_a_motor_without_sensor_electrode_runs_fixed_frequency():
    cfg = load_config("two_sided")
    assert not cfg.sensor_electrode
    d = Driver(cfg)
    lo, hi = cfg.frequency.band_hz
    fb = Feedback(t=0.0, sensor_available=False)
    d.command(command(t=0.0))
    for k in range(300):
        out, status = d.update(dataclasses.replace(fb, t=0.01 * k))
        d.command(command(t=0.01 * k))
    assert status.tracking_mode == TrackingMode.FIXED_FREQUENCY
    assert out.frequency == pytest.approx(cfg.frequency.default_fixed_hz)
    assert status.state == State.TRACKING and "no sensor electrode" in status.message


# -- reversal ---------------------------------------------------------------------------------------------------


def test_reversal_ramps_through_zero_before_the_phase_flips():
    driver, plant, cmd, _ = start(5.0, encoder=True)
    f0 = driver.applied.frequency
    log = run(driver, plant, 3.0, dataclasses.replace(cmd, direction=-1))
    rev = [(o, s) for o, s, _ in log if s.state == State.REVERSING]
    assert rev, "no REVERSING state"
    flip = next(i for i, (o, _, _) in enumerate(log) if o.phase_b < 0)
    assert log[flip][0].amplitude_a == 0.0 and log[flip - 1][0].amplitude_a == 0.0  # flipped at zero output
    assert all(o.frequency == pytest.approx(f0, abs=5.0) for o, _ in rev)  # frequency held meanwhile
    up = next(i for i in range(flip, len(log)) if log[i][0].amplitude_a > 0.0)
    assert abs(log[up - 1][2]["speed"]) < CFG.protection.reversal_speed_rad_s + 0.2  # restarted from ~rest
    _, status, snap = log[-1]
    assert status.state == State.TRACKING and status.phase_b == pytest.approx(-math.pi / 2)
    assert snap["speed"] < -0.9 * SPEED
    assert status.speed_setpoint == -SPEED
    assert driver.pullout_count == 0


@pytest.mark.parametrize("idle", [1.0, 0.03])  # [s]: at zero output, or while the output still ramps down
def test_a_restart_from_idle_the_other_way_flips_the_phase_at_zero_output(idle):
    driver, plant, cmd, _ = start(5.0, encoder=True)
    idling = run(driver, plant, idle, dataclasses.replace(cmd, speed_setpoint=0.0))  # the output ramps to zero
    log = run(driver, plant, 3.0, dataclasses.replace(cmd, direction=-1))
    both = idling + log
    flip = next(i for i, (o, _, _) in enumerate(both) if o.phase_b < 0)
    assert both[flip - 1][0].amplitude_a == 0.0 or both[flip][0].amplitude_a == 0.0  # it flips from zero output
    assert all(o.phase_b > 0.0 for o, _, _ in both[:flip])
    assert all(o.phase_b == pytest.approx(-math.pi / 2) for o, _, _ in both[flip:] if o.amplitude_a > 0.0)
    _, status, snap = log[-1]
    assert status.state == State.TRACKING and status.fault_flags == 0
    assert snap["speed"] < -0.9 * SPEED


# An amplitude target above what the double can reach anywhere above its jump.
UNREACHABLE = {"tracking.calibration_sensor_v": list(CFG.tracking.calibration_sensor_v[:-1]) + [1000.0]}


# -- pull-out ------------------------------------------------------------------------------------------------


def test_pullout_is_detected_recovered_by_a_jump_up_and_not_repeated():
    # No squeal floor and a wrong factory resonance: the sweep toward an unreachable target crosses the jump.
    cfg = CFG.with_overrides({"frequency.nominal_resonance_hz": 38000.0, **UNREACHABLE}).with_rotor("0.095")
    assert cfg.lowest_stable_hz == 0.0
    cmd = command(speed_setpoint=1000.0)  # beyond the calibration: the largest amplitude target
    driver, plant, _, log = start(12.0, cfg=cfg, cmd=cmd, encoder=True)  # encoder: stall by speed only
    assert driver.pullout_count >= 1
    i = next(k for k, (_, s, _) in enumerate(log) if s.state == State.PULLOUT_RECOVERY)
    assert log[i][0].frequency == cfg.frequency.start_hz  # jumped back up
    assert log[i][1].fault_flags & Fault.PULLOUT
    assert log[i - 1][2]["collapsed"] or log[i - 2][2]["collapsed"]
    # the learned resonance now keeps the frequency above the jump
    true_res = log[-1][2]["resonance"]
    assert log[-1][1].resonance_estimate == pytest.approx(true_res, abs=100.0)
    assert log[-1][1].state == State.TRACKING
    assert driver.pullout_count == 1
    assert not log[-1][2]["collapsed"]


def test_repeated_pullouts_fault():
    cfg = CFG.with_overrides({"frequency.nominal_resonance_hz": 38000.0, "protection.max_pullouts": 0,
                              **UNREACHABLE}).with_rotor("0.095")
    driver, plant, _, log = start(10.0, cfg=cfg, cmd=command(speed_setpoint=1000.0))
    assert log[-1][1].state == State.FAULT
    assert log[-1][1].fault_flags & Fault.PULLOUT and "pullout" in log[-1][1].active_faults
    assert not log[-1][0].enable


# -- protections --------------------------------------------------------------------------------------------


def test_floor_is_the_lowest_stable_frequency_compensated_for_temperature():
    driver, plant, cmd, log = start(2.0, plant=PlantDouble(k_hz=800.0, temperature=40.0, ambient=40.0))
    floor = log[-1][1].frequency_floor
    assert floor == pytest.approx(40600.0 * (1 - 4e-4 * 10.0), abs=1.0)
    cfg = CFG.with_overrides({"frequency.nominal_resonance_hz": 41000.0})
    _, _, _, log = start(2.0, cfg=cfg)
    assert log[-1][1].frequency_floor == pytest.approx(41000.0 * (1 - 4e-4 * (22.0 - 30.0)) + 150.0, abs=2.0)


def test_without_a_thermistor_the_resonance_estimate_follows_the_tracking_frequency():
    driver = Driver(CFG)
    plant = PlantDouble(k_hz=800.0)
    run(driver, plant, 5.0, command(), thermistor=False)
    est0, f0 = driver.last_status.resonance_estimate, driver.applied.frequency
    assert est0 == pytest.approx(CFG.frequency.nominal_resonance_hz, abs=20.0)  # factory value, uncompensated
    assert driver.last_status.values["resonance_source"] == "factory, following the tracking frequency"
    run(driver, plant, 40.0, command(), heat=0.3, thermistor=False)
    s = driver.last_status
    assert math.isnan(s.motor_temperature)
    assert s.resonance_estimate - est0 == pytest.approx(driver.applied.frequency - f0, abs=15.0)  # 1 s smoothing lag
    assert s.resonance_estimate < est0 - 50.0
    assert s.frequency_floor == pytest.approx(40600.0)  # lowest stable frequency, not compensated: conservative


def test_a_target_below_the_floor_stops_at_the_floor():
    cfg = dataclasses.replace(CFG, rotors={"nom": {"lowest_stable_hz": 41800.0}})  # above the table's top
    _, plant, _, log = start(6.0, cfg=cfg, cmd=command(speed_setpoint=1000.0))
    status = log[-1][1]
    assert status.frequency == pytest.approx(status.frequency_floor, abs=1.0)
    assert not any(p["collapsed"] for _, _, p in log)
    assert "at the frequency floor" in status.message


def test_over_temperature_derates_then_shuts_down_with_hysteresis():
    driver, plant, cmd, log = start(5.0, plant=PlantDouble(k_hz=800.0, damping_per_k=0.0))
    a_full = log[-1][1].sensor_amplitude_target
    plant.temperature = plant.ambient = 67.5
    log = run(driver, plant, 3.0, cmd)
    s = log[-1][1]
    assert s.state == State.DERATED and s.fault_flags & Fault.OVER_TEMPERATURE
    assert s.sensor_amplitude_target == pytest.approx(0.75 * a_full, rel=0.005)  # halfway: 1 - 0.5 * 0.5
    assert log[-1][2]["amplitude"] == pytest.approx(0.75 * a_full, rel=0.03)
    plant.temperature = plant.ambient = 76.0
    log = run(driver, plant, 0.2, cmd)
    assert log[-1][1].state == State.FAULT and not log[-1][0].enable
    plant.temperature = plant.ambient = 72.0  # below the limit, inside the hysteresis
    log = run(driver, plant, 0.5, cmd)
    assert log[-1][1].state == State.FAULT
    plant.temperature = plant.ambient = 69.0
    log = run(driver, plant, 0.2, cmd)
    assert log[0][1].state == State.SWEEPING  # restarts with a sweep


def test_stall_with_encoder():
    driver, plant, cmd, _ = start(5.0, encoder=True)
    plant.load_torque = 1.0  # above the double's stall torque (~0.5 N m)
    log = run(driver, plant, 3.0, cmd)
    assert log[-1][1].state == State.FAULT and log[-1][1].fault_flags & Fault.STALL
    assert not log[-1][0].enable
    # reset by a disable/enable edge
    run(driver, plant, 0.1, dataclasses.replace(cmd, enable=False))
    plant.load_torque = 0.0
    log = run(driver, plant, 5.0, cmd)
    assert log[-1][1].state == State.TRACKING


def test_stall_without_encoder_is_an_unreachable_target_at_the_floor():
    # A heavy load that damps the vibration (here: the curve constant collapses) keeps the amplitude low.
    driver, plant, cmd, _ = start(5.0)
    plant.k_hz = 150.0
    log = run(driver, plant, 4.0, cmd)
    assert log[-1][1].state == State.FAULT and log[-1][1].fault_flags & Fault.STALL
    assert any(s.values.get("at_floor") for _, s, _ in log)


def test_command_timeout_turns_the_output_off_and_commands_restart_it():
    driver, plant, cmd, _ = start(5.0)
    log = run(driver, plant, 1.0, None)  # no more commands
    t_off = next(p["t"] for _, s, p in log if s.state == State.TIMEOUT)
    assert t_off - 5.0 == pytest.approx(0.5, abs=0.02)
    assert not log[-1][0].enable and log[-1][1].state == State.TIMEOUT
    log = run(driver, plant, 0.1, cmd)
    assert log[0][1].state == State.SWEEPING


def test_disable_turns_the_output_off_at_once():
    driver, plant, cmd, _ = start(5.0)
    log = run(driver, plant, 0.05, dataclasses.replace(cmd, enable=False))
    assert log[0][1].state == State.DISABLED and not log[0][0].enable and log[0][0].amplitude_a == 0.0


# -- faults -----------------------------------------------------------------------------------------------------


def test_sensor_disconnected_faults_instead_of_chasing_the_frequency_down():
    driver, plant, cmd, _ = start(5.0)
    f0 = driver.applied.frequency
    assert driver.inject(Injection.SENSOR_DISCONNECTED, True)[0]
    log = run(driver, plant, 1.0, cmd)
    i = next(k for k, (_, s, _) in enumerate(log) if s.state == State.FAULT)
    assert i * 0.01 <= 0.1
    assert min(o.frequency for o, _, _ in log) >= f0 - 50.0
    assert not any(p["collapsed"] for _, _, p in log)
    s = log[-1][1]
    assert s.fault_flags & Fault.SENSOR_DISCONNECTED and "sensor_disconnected" in s.active_faults
    assert not log[-1][0].enable
    driver.inject(Injection.SENSOR_DISCONNECTED, False)
    log = run(driver, plant, 5.0, cmd)
    assert log[0][1].state == State.SWEEPING and log[-1][1].state == State.TRACKING


def test_sensor_noise_is_flagged_filtered_and_tracking_stays_stable():
    driver, plant, cmd, _ = start(5.0)
    f0 = driver.applied.frequency
    driver.inject(Injection.SENSOR_NOISY, True, 5.0)  # ~7 % of the amplitude
    log = run(driver, plant, 20.0, cmd)
    s = log[-1][1]
    assert s.state == State.TRACKING and s.fault_flags & Fault.SENSOR_NOISY
    amps = [p["amplitude"] for _, _, p in log[200:]]
    assert max(abs(a / s.sensor_amplitude_target - 1) for a in amps) < 0.08  # degraded but held
    assert max(abs(o.frequency - f0) for o, _, _ in log) < 150.0
    assert driver.pullout_count == 0
    driver.inject(Injection.SENSOR_NOISY, False)
    log = run(driver, plant, 5.0, cmd)
    assert not log[-1][1].fault_flags & Fault.SENSOR_NOISY


def test_supply_sag_limits_the_output_and_is_reported():
    driver, plant, cmd, log = start(5.0)
    v_nominal_bus = log[-1][1].supply_voltage
    f0 = driver.applied.frequency
    driver.inject(Injection.SUPPLY_SAG, True, 0.3)
    log = run(driver, plant, 5.0, cmd)
    s, out = log[-1][1], log[-1][0]
    assert s.supply_voltage < 0.72 * v_nominal_bus
    assert out.amplitude_a <= CFG.supply.boost_gain * s.supply_voltage + 1e-6
    assert out.amplitude_a < 0.8 * CFG.output.voltage_peak
    assert s.fault_flags & Fault.SUPPLY_SAG and s.values["saturated"]
    assert s.state == State.TRACKING  # still running: the amplitude hold moved the frequency down
    assert out.frequency < f0
    driver.inject(Injection.SUPPLY_SAG, True, 0.6)  # below the undervoltage trip
    log = run(driver, plant, 0.2, cmd)
    assert log[-1][1].state == State.FAULT and not log[-1][0].enable


def test_phase_lost_is_detected_by_current_imbalance():
    driver, plant, cmd, _ = start(5.0)
    driver.inject(Injection.PHASE_LOST, True, 1.0)
    log = run(driver, plant, 0.5, cmd)
    assert log[0][0].amplitude_b == 0.0 and log[0][0].amplitude_a > 0.0
    i = next(k for k, (_, s, _) in enumerate(log) if s.state == State.FAULT)
    assert i * 0.01 <= 0.1
    assert log[-1][1].fault_flags & Fault.PHASE_LOST and not log[-1][0].enable
    assert driver.inject(Injection.PHASE_LOST, True, 0.5)[0] is False  # magnitude must name the phase


def test_amplifier_fault_latches_until_cleared():
    driver, plant, cmd, _ = start(5.0)
    driver.inject(Injection.AMPLIFIER_FAULT, True)
    log = run(driver, plant, 0.3, cmd)
    assert log[0][1].state == State.FAULT and not log[0][0].enable
    run(driver, plant, 0.1, dataclasses.replace(cmd, enable=False))
    log = run(driver, plant, 0.3, cmd)  # re-enabling does not clear an active trip
    assert log[-1][1].state == State.FAULT and log[-1][1].fault_flags & Fault.AMPLIFIER
    driver.inject(Injection.AMPLIFIER_FAULT, False)
    log = run(driver, plant, 5.0, cmd)
    assert log[0][1].state == State.SWEEPING and log[-1][1].state == State.TRACKING


def test_unknown_fault_is_refused():
    assert Driver(CFG).inject(9, True)[0] is False


# -- speed loops -------------------------------------------------------------------------------------------------


@pytest.mark.parametrize("mode", [SpeedMode.VIA_FREQUENCY, SpeedMode.VIA_PHASE, SpeedMode.VIA_AMPLITUDE])
@pytest.mark.parametrize("tracking", [TrackingMode.AMPLITUDE_HOLD, TrackingMode.FIXED_FREQUENCY])
def test_speed_loops_reach_the_setpoint(mode, tracking):
    sp = 15.0  # inside every loop's range on the double (12.4 rad/s at the top of the band)
    # fixed: 41.2 kHz, where the double's sensor stays below the vibration limit (1.5 x the table's top)
    cmd = command(speed_setpoint=sp, speed_mode=mode, tracking_mode=tracking, fixed_frequency=41200.0)
    # on the double, speed at a fixed frequency scales with the voltage down to 0 V (unlike the real motor's)
    cfg = CFG.with_overrides({"output.min_voltage_peak": 30.0})
    driver, plant, _, log = start(10.0, cfg=cfg, cmd=cmd, encoder=True)
    s = log[-1][1]
    assert s.speed_mode == mode and s.state == State.TRACKING
    assert plant.speed == pytest.approx(sp, rel=0.03)
    assert s.speed_measured == pytest.approx(sp, rel=0.05)
    # a load step is rejected
    plant.load_torque = 0.05
    run(driver, plant, 5.0, cmd)
    assert plant.speed == pytest.approx(sp, rel=0.03)


def test_closed_speed_modes_without_encoder_fall_back_to_open_loop():
    _, _, _, log = start(1.0, cmd=command(speed_mode=SpeedMode.VIA_FREQUENCY))
    s = log[-1][1]
    assert s.speed_mode == SpeedMode.OPEN_LOOP and "need the encoder" in s.message
    assert math.isnan(s.speed_measured)


# -- determinism -------------------------------------------------------------------------------------------------


def test_identical_inputs_give_identical_outputs():
    def once():
        d = Driver(CFG, seed=3)
        d.inject(Injection.SENSOR_NOISY, True, 2.0)
        return [(o.frequency, o.amplitude_a, s.state) for o, s, _ in run(d, PlantDouble(k_hz=800.0), 4.0, command())]

    assert once() == once()


# -- output stage ------------------------------------------------------------------------------------------------


def test_supply_sags_with_the_load_and_limits_at_its_current_limit():
    from twm_driver_emu.driver.output_stage import bus_voltage

    v0, i0 = bus_voltage(CFG, 0.0, 0.0, 0.0, 0.0)
    v1, i1 = bus_voltage(CFG, 0.0, 20.0, 0.5, 0.5)
    s = CFG.supply
    assert i0 == pytest.approx(s.quiescent_power_w / v0)
    assert v0 == pytest.approx(s.voltage_v - s.internal_resistance_ohm * i0)
    assert v1 < v0 and v1 == pytest.approx(s.voltage_v - s.internal_resistance_ohm * i1)
    assert i1 == pytest.approx((20.0 + 0.5 * CFG.output.output_resistance_ohm * 0.5) / s.efficiency / v1
                               + s.quiescent_power_w / v1)
    v2, i2 = bus_voltage(CFG, 0.0, 200.0, 1.0, 1.0)  # beyond the current limit: the bus collapses
    assert i2 == s.current_limit_a and v2 < 0.5 * s.voltage_v
    assert bus_voltage(CFG, 0.25, 0.0, 0.0, 0.0)[0] == pytest.approx(0.75 * v0, rel=0.01)


def test_over_current_folds_back_and_trips_the_amplifier():
    driver, plant, cmd, _ = start(5.0)
    plant.capacitance = 45e-9  # ~1.6 A at 150 Vp: above the 1.5 A limit
    log = run(driver, plant, 2.0, cmd)
    assert any(s.values["foldback"] < 1.0 for _, s, _ in log)
    assert log[-1][0].amplitude_a < CFG.output.voltage_peak
    assert log[-1][1].state != State.FAULT
    plant.capacitance = 100e-9  # ~3.6 A: above the trip level
    driver2 = Driver(CFG)
    log = run(driver2, plant, 1.0, cmd)
    assert log[-1][1].state == State.FAULT and log[-1][1].fault_flags & Fault.AMPLIFIER


# -- regressions: direction at start, noise ---------------------------------------------------------------------


def test_the_output_starts_from_rest_in_the_commanded_direction():
    """From zero output the phase takes the commanded sign at once: it used to slew through zero with the
    amplitude already rising, a standing wave the sensor check took for a disconnected sensor."""
    stage = OutputStage(CFG)
    stage.phase = math.pi / 2  # the last run's direction
    amplitude = stage.step(0.01, CFG.output.voltage_peak, CFG.frequency.start_hz, -math.pi / 2, 24.0, 0.0,
                           CFG.frequency.band_hz[0], CFG.frequency.band_hz[1])
    assert amplitude > 0.0 and stage.phase == -math.pi / 2


def test_restart_in_the_other_direction_after_a_disable_runs_without_a_fault():
    driver, plant, cmd, _ = start(3.0)
    run(driver, plant, 0.5, dataclasses.replace(cmd, enable=False))
    log = run(driver, plant, 3.0, dataclasses.replace(cmd, direction=-1))
    on = [out for out, _, _ in log if out.enable]
    assert on and all(out.phase_b == -math.pi / 2 for out in on)
    assert all(s.fault_flags == 0 for _, s, _ in log)
    assert log[-1][1].state == State.TRACKING


def test_large_speed_steps_without_noise_are_not_a_noisy_sensor():
    """The amplitude hold moving the sensor amplitude after a setpoint step is the signal, not noise."""
    driver, plant, cmd, log = start(2.0, cmd=command(speed_setpoint=5.0))
    for speed in (30.0, 2.0, 25.0, 8.0):
        log += run(driver, plant, 1.5, dataclasses.replace(cmd, speed_setpoint=speed))
    assert not any(s.fault_flags & Fault.SENSOR_NOISY for _, s, _ in log)


def test_injected_sensor_noise_is_flagged_and_a_fluctuating_vibration_is_not():
    """SENSOR_NOISY is the sensor channel's own noise (the phase currents are steady); when the currents
    fluctuate as well the vibration itself does (a contact instability), and the driver raises its floor
    above the frequency where it happens instead."""
    driver, plant, cmd, _ = start(3.0)
    driver.inject(Injection.SENSOR_NOISY, True, 5.0)  # ~7 % of the amplitude
    log = run(driver, plant, 3.0, cmd)
    assert log[-1][1].fault_flags & Fault.SENSOR_NOISY
    driver.inject(Injection.SENSOR_NOISY, False)
    run(driver, plant, 3.0, cmd)
    floor = driver.last_status.frequency_floor
    step = [0]

    def squeal(k, driver, plant):  # the vibration beats from sample to sample
        step[0] += 1
        plant.amplitude *= 1.0 + 0.6 * (-1) ** step[0]

    log = run(driver, plant, 1.0, cmd, on_step=squeal)
    assert not any(s.fault_flags & Fault.SENSOR_NOISY for _, s, _ in log)
    assert any("contact instability" in n for _, s, _ in log for n in s.notes)
    assert driver.last_status.frequency_floor > floor + CFG.protection.instability_margin_hz - 1.0
