"""Scenario runs against the real model and driver nodes: headless stepping (what each step does, when, and
that the same inputs give the same states), resimulation of a recorded run's commands into fresh nodes
(bit-identical states), and a short real-time run."""

import json
import math

import pytest
import yaml
from twm_bag_compare import by_topic, plain, read_both

from twm_tools.bag_reader import Bag
from twm_tools.scenario import parse
from twm_tools.scenario_runner import EVENT_TOPIC, RECORDED_TOPICS, Resimulation, ScenarioRunner

pytestmark = pytest.mark.ros

RATE = 100  # the model's default publish rate [Hz]

SHORT = {
    "schema": "twm-scenario/1",
    "name": "short",
    "description": "a few seconds exercising every kind of step",
    "duration": 3.0,
    "model": {"preset": "usr60", "ambient_temperature": 25.0, "cooling": "forced_air", "cooling_air_temperature": 25.0},
    "driver": {"preset": "usr60"},
    "steps": [
        {"enable": True, "direction": 1, "speed": 12.0, "note": "go"},
        {"at": 1.5, "load": {"constant_torque": 0.15}},
        {"at": 2.0, "ambient": 27.5, "fault": {"inject": "supply_sag", "magnitude": 0.2}},
        {"at": 2.5, "fault": {"clear": "supply_sag"}, "speed": 6.0},
    ],
}


def stamp_ns(msg):
    return msg.header.stamp.sec * 1_000_000_000 + msg.header.stamp.nanosec


def by_stamp(bag_dir, topic):
    """{stamp: plain message} (the last one when a stamp repeats)."""
    with Bag(bag_dir) as bag:
        return {stamp_ns(m): plain(m) for _, m in bag.decoded([topic])}


def first_difference(a, b):
    """The first common stamp where two runs' messages differ (None if none), and how many stamps are common."""
    common = sorted(set(a) & set(b))
    for t in common:
        if a[t] != b[t]:
            return t, len(common)
    return None, len(common)


@pytest.fixture(scope="module")
def short_run(tmp_path_factory):
    run_dir = tmp_path_factory.mktemp("runs") / "short"
    result = ScenarioRunner(parse(SHORT, "short.yaml"), mode="stepping", run_dir=run_dir).run()
    return result


def test_run_directory_holds_the_bag_the_scenario_and_how_it_ran(short_run):
    d = short_run.run_dir
    assert (d / "bag" / "metadata.yaml").is_file() and (d / "scenario.yaml").is_file()
    info = yaml.safe_load((d / "run.yaml").read_text())
    assert info["scenario"] == "short" and info["mode"] == "stepping"
    assert info["model_parameters"]["mode"] == "stepping" and info["driver_parameters"]["use_sim_time"] is True
    assert set(info["exit_codes"]) == {"model", "driver"}  # (how the nodes stop on SIGINT is their own tests' business)
    assert (d / "logs" / "model.log").is_file() and (d / "logs" / "driver.log").is_file()
    assert short_run.sim_duration == pytest.approx(3.0)
    assert short_run.ticks == 3 * RATE


def test_every_topic_is_recorded_on_every_step(short_run):
    records = by_topic(read_both(short_run.bag))  # rosbags and mcap-ros2-support agree message by message
    with Bag(short_run.bag) as bag:
        assert {t: len(m) for t, m in records.items()} == {t: i.message_count for t, i in bag.topics.items()}
        assert set(RECORDED_TOPICS) | {"/twm/driver_command", EVENT_TOPIC} <= set(bag.topics)
        assert bag.custom_data["scenario"] == "short" and bag.custom_data["preset"] == "usr60"
        for topic in ("/twm/motor_state", "/twm/electrical_feedback", "/twm/driver_status", "/twm/drive_command"):
            stamps = sorted({stamp_ns(m) for _, m in bag.decoded([topic])})
            steps = [round(s / 1e7) for s in stamps]
            # one message per 10 ms step from the first to the end (t = 0 may precede the recorder's subscription;
            # the model publishes the step after the last command too)
            assert steps == list(range(steps[0], steps[-1] + 1)), f"{topic}: {steps[:5]}...{steps[-3:]}"
            assert steps[0] <= 1 and steps[-1] in (3 * RATE, 3 * RATE + 1), f"{topic}: {steps[:5]}...{steps[-3:]}"
        commands = [m for _, m in bag.decoded(["/twm/driver_command"])]
    assert [stamp_ns(c) for c in commands] == [k * 10_000_000 for k in range(3 * RATE + 1)]  # a heartbeat per step
    assert all(c.enable and c.direction == 1 for c in commands)
    assert {c.speed_setpoint for c in commands if stamp_ns(c) < 2.5e9} == {12.0}
    assert {c.speed_setpoint for c in commands if stamp_ns(c) >= 2.5e9} == {6.0}


def test_steps_take_effect_at_their_time(short_run):
    states = by_stamp(short_run.bag, "/twm/motor_state")
    status = by_stamp(short_run.bag, "/twm/driver_status")

    def at(table, seconds):
        return table[round(seconds * 1e9)]

    assert at(states, 1.49)["load_torque"] == 0.0
    assert at(states, 1.51)["load_torque"] == pytest.approx(0.15)  # SetLoad before the command stamped 1.5
    assert at(states, 1.99)["ambient_temperature"] == pytest.approx(25.0)
    assert at(states, 2.01)["ambient_temperature"] == pytest.approx(27.5)
    assert at(status, 1.99)["fault_flags"] & 4 == 0
    assert at(status, 2.01)["fault_flags"] & 4 == 4  # FAULT_SUPPLY_SAG
    assert "SUPPLY_SAG" in " ".join(at(status, 2.2)["active_faults"]).upper()
    assert at(status, 2.6)["fault_flags"] & 4 == 0
    assert at(states, 1.4)["speed"] > 1.0  # it started and runs
    with Bag(short_run.bag) as bag:
        events = [(raw.log_time, json.loads(m.data)) for raw, m in bag.decoded([EVENT_TOPIC])]
    kinds = [(t / 1e9, e["kind"]) for t, e in events]
    assert (1.5, "load") in kinds and (2.0, "model_params") in kinds and (2.0, "fault") in kinds
    assert kinds[-1][1] == "end" and ("go" in events[0][1]["text"] or any("go" in e["text"] for _, e in events))


def test_the_same_scenario_gives_the_same_states(short_run, tmp_path):
    again = ScenarioRunner(parse(SHORT, "short.yaml"), mode="stepping", run_dir=tmp_path / "again").run()
    for topic in ("/twm/motor_state", "/twm/driver_status", "/twm/drive_command"):
        a, b = by_stamp(short_run.bag, topic), by_stamp(again.bag, topic)
        diff, common = first_difference(a, b)
        assert common >= 3 * RATE
        assert diff is None, f"{topic} differs first at t = {diff / 1e9:.2f} s:\n{a[diff]}\n{b[diff]}"


@pytest.mark.parametrize("drive_commands", [False, True], ids=["driver_commands", "drive_commands"])
def test_replaying_the_commands_into_fresh_nodes_reproduces_the_states(short_run, tmp_path, drive_commands):
    result = Resimulation(short_run.bag, drive_commands=drive_commands, run_dir=tmp_path / "resim").run()
    a, b = by_stamp(short_run.bag, "/twm/motor_state"), by_stamp(result.bag, "/twm/motor_state")
    diff, common = first_difference(a, b)
    assert common >= 3 * RATE
    assert diff is None, f"MotorState differs first at t = {diff / 1e9:.2f} s:\n{a[diff]}\n{b[diff]}"
    for field in ("speed", "stator_temperature", "input_power"):
        assert all(math.isfinite(m[field]) for m in b.values())


def test_a_real_time_run_follows_the_wall_clock(tmp_path):
    doc = dict(SHORT, duration=2.0, steps=[{"enable": True, "speed": 10.0}, {"at": 1.0, "load": {"constant_torque": 0.1}}])
    result = ScenarioRunner(parse(doc, "rt.yaml"), mode="realtime", run_dir=tmp_path / "rt").run()
    assert result.sim_duration >= 2.0
    with Bag(result.bag) as bag:
        states = [m for _, m in bag.decoded(["/twm/motor_state"])]
        span = (bag.end_ns - bag.start_ns) / 1e9
    assert len(states) > 50 and 1.5 < span < 10.0
    assert any(s.load_torque == pytest.approx(0.1) for s in states)


def test_the_shipped_fault_drill_injects_every_fault_the_driver_reports(tmp_path):
    from twm_tools import scenario

    result = ScenarioRunner(scenario.load("fault_drill"), mode="stepping", run_dir=tmp_path / "drill").run()
    status = by_stamp(result.bag, "/twm/driver_status")
    feedback = by_stamp(result.bag, "/twm/electrical_feedback")

    def flags(t):
        return status[round(t * 1e9)]["fault_flags"]

    # each window of the drill (see fault_drill.yaml): the driver's fault bit is up inside, down before
    for t_in, t_before, bit in ((5.5, 3.9, 4), (17.5, 15.9, 1), (25.5, 23.9, 8), (32.0, 30.9, 16)):
        assert flags(t_in) & bit, f"fault bit {bit} not set at {t_in} s: {status[round(t_in * 1e9)]}"
        assert not flags(t_before) & bit
    # a noisy sensor is not necessarily a detected fault, but the driver measures the noise
    noisy = [status[t]["sensor_amplitude"] - feedback[t]["sensor_amplitude"] for t in status
             if 10.5e9 <= t < 13e9 and t in feedback]
    quiet = [status[t]["sensor_amplitude"] - feedback[t]["sensor_amplitude"] for t in status
             if 8e9 <= t < 10e9 and t in feedback]
    assert max(abs(x) for x in noisy) > 0.5 > max(abs(x) for x in quiet)
