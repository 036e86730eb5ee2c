"""Bad input to the motor and its driver, in process (the nodes' own cores, as the engine runs them): refused
with a message naming field, value and allowed range, the last good state kept, nothing crashes, nothing
published turns NaN or non-physical."""

import math
import re

import pytest

from twm_driver_emu.driver import Command, Feedback, Injection
from twm_driver_emu.runtime import DriverRuntime
from twm_driver_emu.runtime import from_parameters as driver_runtime
from twm_model.runtime import from_parameters as motor_runtime
from twm_tools.engine import Session
from twm_tools.scenario_runner import RunError

GO = dict(enable=True, direction=1, speed_setpoint=12.0)
#: The model's envelope (twm_model.interface.ENVELOPE): |speed| [rad/s], the hottest temperature [degC].
MAX_SPEED, MAX_TEMPERATURE = 1000.0, 300.0
MS = 1_000_000


def finite_states(session):
    """Every published MotorState and DriverStatus field is finite, apart from the driver's documented NaNs."""
    nan_ok = {"speed_measured", "sensor_amplitude_target", "resonance_estimate", "sensor_amplitude", "sensor_phase",
              "motor_temperature"}
    for s in session.series():
        for name, v in vars(s.state).items():
            if isinstance(v, float):
                assert math.isfinite(v), (s.t, name, v)
        for name, v in vars(s.status).items():
            if isinstance(v, float) and name not in nan_ok:
                assert math.isfinite(v), (s.t, name, v)
    return True


@pytest.fixture
def running():
    session = Session()
    session.set_command(**GO)
    session.run(1.0)
    return session


# ---- the model ---------------------------------------------------------------------------------------------


@pytest.mark.parametrize(("field", "value", "allowed"), [
    ("constant_torque", 1e308, "[-5, 5] N m"), ("viscous", 1e308, "[0, 100] N m s/rad"),
    ("stiffness", 1e308, "[0, 10] N m/rad"), ("constant_torque", 1e6, "[-5, 5] N m"),
    ("inertia", -1.0, "[0, 1] kg m^2"), ("spring_zero", math.nan, "must be finite"),
])
def test_set_load_out_of_range_is_refused_and_the_load_kept(running, field, value, allowed):
    with pytest.raises(RunError, match=rf"SetLoad\.{field} = .*{re.escape(allowed)}"):
        running.set_load(**{field: value})
    running.run(2.0)
    assert finite_states(running) and running.series()[-1].state.speed > 5.0  # still running, unloaded


def test_a_load_torque_message_out_of_range_is_refused(running):
    running.set_load(use_topic=True)
    with pytest.raises(RunError, match=r"load_torque\.data = 1e\+308: outside \[-5, 5\] N m"):
        running.plant.load_torque(1e308)
    running.run(2.0)
    assert finite_states(running)


@pytest.mark.parametrize("ambient", [-300.0, -1e308, 1e6, math.inf])
def test_ambient_temperature_out_of_range_is_refused(running, ambient):
    with pytest.raises(RunError, match=r"twm_model\.ambient_temperature = .*\[-40, 100\] degC"):
        running.set_model_parameters(ambient_temperature=ambient)
    with pytest.raises(RunError, match="ambient_temperature"):
        Session(model_params={"ambient_temperature": ambient})


def test_a_load_that_overpowers_the_motor_stops_the_model_not_the_numbers(running):
    """Backdriven without limit (a constant torque beyond what the contact holds), the rotor would leave every
    physical range; the model stops at its envelope, holds the last good state and says why."""
    running.set_load(constant_torque=2.0)
    running.run(3.0)
    assert finite_states(running)
    assert all(abs(s.state.speed) <= MAX_SPEED for s in running.series())
    assert all(s.state.stator_temperature <= MAX_TEMPERATURE for s in running.series())
    last = running.series()[-1].state
    assert last.solver_status == 4  # MotorState.SOLVER_FAILED
    errors = [d for _, d in running.diagnostics if d["level"] == b"\x02" and d["name"] == "twm_model: motor"]
    assert errors and "rotor speed" in errors[0]["message"] and "Reset" in errors[0]["message"]
    running.set_load(constant_torque=0.0)
    running.reset()
    running.set_command(enable=False)  # the driver's latched faults clear on the next enable
    running.run(3.1)
    running.set_command(**GO)
    running.run(7.0)
    assert running.series()[-1].state.solver_status != 4 and running.series()[-1].state.speed > 5.0


def test_a_drive_command_stamped_in_the_future_does_not_answer_the_lockstep():
    rt = motor_runtime({"mode": "stepping"})
    rt.advance(0)
    on = dict(enable=True, amplitude_a=150.0, amplitude_b=150.0, frequency=40.8e3, phase_b=math.pi / 2)
    refused = rt.command(100_000 * MS, 0, **on)
    assert refused and "DriveCommand.header.stamp = 100: more than 1 s ahead" in refused
    assert rt.latest_stamp_ns < 10 * MS  # the steps up to 100 s are not answered by it
    assert rt.command(10 * MS, 0, **on) is None and rt.latest_stamp_ns == 10 * MS


# ---- the driver ----------------------------------------------------------------------------------------------

TRACKING_KEYS = ["tracking.rated_speed_rad_s", "tracking.stop_below_rad_s", "tracking.amplitude_gain_hz_per_s",
                 "tracking.sweep_done_fraction", "tracking.sensor_filter_s", "tracking.noisy_filter_s",
                 "tracking.noisy_gain_factor", "tracking.phase_gain_hz_per_s_per_rad"]
BAD_SETTINGS = [
    ("supply.efficiency", 0.0), ("speed_loop.encoder_counts_per_rev", 0), ("supply.voltage_v", -24.0),
    ("supply.efficiency", -1.0), ("protection.max_pullouts", -1), ("output.amplitude_slew_v_per_s", -1500.0),
    ("speed_loop.encoder_counts_per_rev", -5), ("tracking.calibration_sensor_v", [0.0, math.nan] * 7),
    ("tracking.calibration_speed_rad_s", [-1.0] * 14), ("tracking.calibration_phase_shift_rad", [0.5] * 14),
    *((key, -1.0) for key in TRACKING_KEYS),
]


@pytest.mark.parametrize(("key", "value"), BAD_SETTINGS, ids=[k for k, _ in BAD_SETTINGS])
def test_a_meaningless_driver_setting_is_refused_at_start_and_at_run_time(key, value):
    with pytest.raises(RunError, match=rf"{key}(\[\d+\])? = "):
        Session(driver_params={key: value})
    session = Session()
    session.set_command(**GO)
    session.run(0.5)
    with pytest.raises(RunError, match=rf"{key}(\[\d+\])? = "):
        session.set_driver_parameters(**{key: value})
    session.run(1.5)
    assert finite_states(session) and session.series()[-1].status.state_name == "sweeping"


def test_sensor_noise_beyond_its_range_is_refused(running):
    with pytest.raises(RunError, match=r"InjectFault\.magnitude \(noise std\) = 1e\+200: outside \(0, 100\] V"):
        running.inject_fault(Injection.SENSOR_NOISY, True, 1e200)
    running.run(2.0)
    assert finite_states(running)


@pytest.mark.parametrize(("fields", "named"), [
    ({"speed_setpoint": math.nan}, "speed_setpoint = nan"), ({"speed_setpoint": math.inf}, "speed_setpoint = inf"),
    ({"speed_setpoint": -5.0}, "speed_setpoint = -5: outside [0, 100] rad/s"),
    ({"speed_setpoint": 1e9}, "speed_setpoint = 1e+09: outside [0, 100] rad/s"),
    ({"speed_setpoint": 1e308}, "speed_setpoint = 1e+308"), ({"direction": 5}, "direction = 5: one of -1, 0, 1"),
    ({"direction": 100}, "direction = 100"), ({"tracking_mode": 7}, "tracking_mode = 7"),
])
def test_a_bad_driver_command_is_refused_with_a_diagnostic_and_the_last_good_one_kept(running, fields, named):
    running.run(3.0)
    running.set_command(**fields)
    n = len(running.diagnostics)
    running.run(3.3)
    refusals = [d for _, d in running.diagnostics[n:] if d["name"] == "twm_driver: inputs"]
    assert len(refusals) == 30 and f"DriverCommand.{named}" in refusals[0]["message"]  # one per command
    values = {kv["key"]: kv["value"] for kv in refusals[-1]["values"]}
    assert values["driver_command_refused"] == "30"
    status = running.series()[-1].status
    assert status.speed_setpoint == 12.0 and status.state_name == "tracking"  # the last good command
    running.run(4.0)  # refused commands do not feed the command watchdog
    assert running.series()[-1].status.state_name == "timeout"


def _output_on(stamp):
    """A driver (no lockstep) on a steady feedback: one command stamped ``stamp`` [s] at t = 0.01 s, none later;
    returns (the first and the last feedback time [s] with the output on, None if never; the runtime)."""
    rt, _ = driver_runtime({}, sim_time=False)
    rt.feedback(Feedback(t=0.0, sensor_amplitude=30.0, sensor_phase=0.0))
    rt.command(Command(t=stamp, **GO))
    on = []
    for k in range(1, 1200):
        for update in rt.feedback(Feedback(t=k * 0.01, sensor_amplitude=30.0, sensor_phase=0.0)):
            if update.applied.enable:
                on.append(update.t)
    return (on[0], on[-1]) if on else None, rt


@pytest.mark.parametrize("stamp", [10.0, 2**31 - 1 + 0.5])
def test_a_command_stamped_in_the_future_cannot_hold_the_watchdog_off(stamp):
    on, rt = _output_on(stamp)
    assert on is None  # refused: it never switched the output on
    assert rt.inputs.refused["driver_command"] == 1 and "more than 1 s ahead" in rt.inputs.last
    on, _ = _output_on(0.9)  # within the tolerance: the watchdog counts from the driver's time, 0 s
    assert on[1] == pytest.approx(0.5, abs=0.011)


def test_feedback_temperature_and_encoder_out_of_range_are_refused():
    rt = DriverRuntime(driver_runtime({})[1], encoder=True)
    assert rt.feedback(Feedback(t=0.0, current_amplitude_a=math.inf)) == []
    assert rt.temperature(0.0, 1e308) == [] and rt.encoder(0.0, 1e300) == []
    assert rt.inputs.refused == {"driver_command": 0, "electrical_feedback": 1, "temperature": 1, "joint_states": 1,
                                 "inject_fault": 0, "parameters": 0}
    assert "JointState.position = 1e+300: outside [-1000000000, 1000000000] rad" in rt.inputs.last
