"""The model node's logic without ROS (twm_model.runtime): commands, both time loops, timeouts, diagnostics."""

import math

import pytest

from twm_model.runtime import WARN, check_parameters, drive_from_command, from_parameters

MS = 1_000_000
ON = dict(enable=True, amplitude_a=150.0, amplitude_b=150.0, frequency=40.8e3, phase_b=math.pi / 2)
OFF = dict(ON, enable=False)


@pytest.fixture(scope="module")
def stepping():
    def make(**params):
        return from_parameters({"mode": "stepping", **params})

    return make


def test_commands_apply_from_their_stamp_and_the_newest_due_one_wins(stepping):
    rt = stepping()
    rt.command(20 * MS, 0, **ON)  # arrives early, applies at 20 ms
    rt.advance(0)
    rt.advance(10 * MS)
    assert rt.sim.drive is None
    rt.command(20 * MS, 0, **dict(ON, frequency=41.0e3))
    rt.advance(20 * MS)
    assert rt.sim.drive.frequency == 41.0e3  # both stamped 20 ms: the one that came last
    assert rt.sim.snapshot().input_power > 0.0


def test_a_disabling_command_switches_the_output_off_at_its_stamp(stepping):
    rt = stepping(command_timeout=0.05)
    rt.command(0, 0, **ON)
    for k in range(5):
        rt.advance(k * 10 * MS)
    assert rt.sim.drive is not None
    for k in range(5, 20):
        rt.command(k * 10 * MS, 0, **OFF)
        assert not rt.advance(k * 10 * MS)  # a disabled command is a command: no timeout
    assert rt.sim.drive is None and rt.counters["timeouts"] == 0 and not rt.timed_out


def test_a_rejected_command_keeps_the_drive_counts_and_still_answers_the_lockstep(stepping):
    rt = stepping()
    rt.command(0, 0, **ON)
    rt.advance(0)
    reason = rt.command(10 * MS, 0, **dict(ON, frequency=10e3))
    assert reason == "drive_command: DriveCommand.frequency = 10000: outside [38500, 45000] Hz"
    assert rt.inputs.refused["drive_command"] == 1 and rt.latest_stamp_ns == 10 * MS
    rt.advance(10 * MS)
    assert rt.sim.drive.frequency == 40.8e3
    diag = rt.event_diagnostic(10 * MS, force=True)
    assert diag.level == WARN and "refused" in diag.message and diag.values["drive_command_refused"] == "1"
    assert diag.values["last_refusal"] == reason


def test_a_command_sent_again_for_a_step_published_again_is_dropped_as_a_repeat(stepping):
    """The driver answers outputs the model published again (it waited long) with the same command again."""
    rt = stepping()
    assert rt.command(0, 0, **dict(ON, frequency=math.nan)) is not None  # refused
    assert rt.command(0, 0, **dict(ON, frequency=math.nan)) is None  # a repeat (NaN equals NaN here): dropped
    assert rt.command(0, 0, **ON) is None and rt.command(0, 0, **ON) is None
    assert rt.inputs.refused["drive_command"] == 1 and rt.inputs.taken["drive_command"] == 1
    assert rt.inputs.repeats["drive_command"] == 2 and len(rt.pending) == 1
    assert not any("repeat" in key for key in rt.event_diagnostic(0).values)
    assert rt.command(10 * MS, 0, **ON) is None and rt.inputs.taken["drive_command"] == 2  # the next step's


def test_without_commands_the_output_goes_off_after_the_timeout(stepping):
    rt = stepping(command_timeout=0.05)
    rt.command(0, 0, **ON)
    timeouts = [rt.advance(k * 10 * MS) for k in range(10)]
    assert timeouts.index(True) == 6  # 60 ms > 50 ms after the last command
    assert rt.sim.drive is None and "timed out" in rt.diagnostic().message


def test_periodic_diagnostics_are_due_once_a_second(stepping):
    rt = stepping()
    due = [k for k in range(0, 250) if rt.due_diagnostic(k * 10 * MS) is not None]
    assert due == [0, 100, 200]


def test_real_time_catches_up_with_the_clock_but_not_after_a_stall(stepping):
    rt = from_parameters({"mode": "realtime"})
    assert rt.catch_up(5_000 * MS) == (False, False)  # the first call sets the origin
    rt.command(0, 5_000 * MS, **ON)
    assert rt.catch_up(5_030 * MS) == (True, False)
    t0 = rt.sim.time
    rt.catch_up(10_000 * MS)  # the process stalled ~5 s: ten periods, not five seconds
    assert rt.sim.time - t0 == pytest.approx(0.1)


def test_the_map_is_read_once_per_process_whoever_hears_of_its_build():
    first = from_parameters({"mode": "stepping"}, progress=lambda done, total: None)
    again = from_parameters({"mode": "stepping"}, progress=lambda done, total: None)
    assert again.sim.map is first.sim.map is from_parameters({"mode": "stepping"}).sim.map


def test_parameters_are_checked_and_unknown_ones_refused():
    assert check_parameters({"cooling": "liquid"}) == \
        "twm_model.cooling = 'liquid': one of natural, forced_air"
    assert check_parameters({"load_viscous": -1.0}) == \
        "twm_model.load_viscous = -1: outside [0, 100] N m s/rad"
    assert check_parameters({"ambient_temperature": math.inf}).startswith("twm_model.ambient_temperature = inf")
    assert check_parameters({"publish_rate": 50.0}) == "publish_rate is fixed at start-up"
    assert check_parameters({"step_sync": False}).startswith("step_sync is read once at start-up")
    with pytest.raises(ValueError, match=r"ambiant_temperature: unknown \(did you mean 'ambient_temperature'"):
        from_parameters({"ambiant_temperature": 30.0})
    with pytest.raises(ValueError, match="frequency"):
        drive_from_command(True, 150.0, 150.0, 1e6, 0.0, (30e3, 50e3))
