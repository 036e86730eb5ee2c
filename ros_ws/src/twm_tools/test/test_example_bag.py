"""bags/example (made by bags/make_example_bag.py): small, complete, readable by both readers; replayed into a
graph it gives back its messages; its driver commands replayed into fresh nodes reproduce its states; it
converts to a Rerun recording that the viewer draws."""

import math
import pathlib
import subprocess
import time

import numpy as np
import pytest
import rclpy
import yaml
from rclpy.executors import SingleThreadedExecutor
from twm_bag_compare import by_topic, plain, read_both
from twm_command import twm_executable

from twm_interface import ros_types
from twm_tools import scenario
from twm_tools.bag_reader import Bag
from twm_tools.engine import Engine
from twm_tools.rerun_view import convert, read_rrd, screenshot
from twm_tools.scenario_runner import EVENT_TOPIC, RECORDED_TOPICS, Resimulation

ROOT = pathlib.Path(__file__).resolve().parents[4]
EXAMPLE = ROOT / "bags" / "example"
REGENERATE = "if the model or driver changed on purpose, regenerate it: .venv/bin/python bags/make_example_bag.py"


def test_example_bag_is_small_complete_and_made_by_the_script():
    assert (ROOT / "bags" / "make_example_bag.py").is_file()
    made = yaml.safe_load((ROOT / "bags" / "example.yaml").read_text())
    assert made["made_by"] == "bags/make_example_bag.py" and made["scenario"] == "example"
    size = sum(p.stat().st_size for p in EXAMPLE.iterdir())
    assert size < 5_000_000
    with Bag(EXAMPLE) as bag:
        assert set(RECORDED_TOPICS) | {"/twm/driver_command", EVENT_TOPIC} <= set(bag.topics)
        assert bag.metadata["version"] == 9
        assert bag.message_count == made["messages"] == bag.metadata["message_count"]
        assert bag.duration_ns >= 5.9e9


def test_example_bag_reads_the_same_with_both_readers():
    records = read_both(EXAMPLE)
    with Bag(EXAMPLE) as bag:
        assert len(records) == bag.message_count
        counts = {name: t.message_count for name, t in bag.topics.items()}
    assert {t: len(m) for t, m in by_topic(records).items()} == counts


@pytest.mark.ros
def test_twm_replay_of_the_example_bag_gives_back_its_messages(tmp_path):
    from twm_tools.recorder import Recorder

    with Bag(EXAMPLE) as bag:
        topics = {t: i.type for t, i in bag.topics.items()}
        total = bag.message_count
    ctx = rclpy.Context()
    rclpy.init(context=ctx)
    try:
        node = rclpy.create_node("example_replay_test", context=ctx)
        executor = SingleThreadedExecutor(context=ctx)
        executor.add_node(node)
        recorder = Recorder(node, tmp_path / "copy", topic_types=topics, time_source="header")
        twm = twm_executable()
        proc = subprocess.Popen([twm, "replay", str(EXAMPLE), "--rate", "4", "--wait-for-subscribers", "30",
                                 "--no-progress"], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        deadline = time.monotonic() + 90
        while not (proc.poll() is not None and recorder.message_count >= total):
            assert time.monotonic() < deadline, f"replay did not deliver every message ({recorder.message_count}/{total})"
            executor.spin_once(timeout_sec=0.02)
        out, err = proc.communicate()
        assert proc.returncode == 0, err
        recorder.close()
        executor.shutdown()
        node.destroy_node()
    finally:
        rclpy.shutdown(context=ctx)
    assert by_topic(read_both(tmp_path / "copy")) == by_topic(read_both(EXAMPLE))


def _states(bag_dir):
    with Bag(bag_dir) as bag:
        return {m.header.stamp.sec * 10**9 + m.header.stamp.nanosec: m for _, m in bag.decoded(["/twm/motor_state"])}


def _same_states(recorded, again):
    """Every recorded MotorState back, to 1e-6 (the bag may come from another machine; on one machine the
    runs are bit-identical, see test_engine_matches_graph)."""
    assert sorted(again) == sorted(recorded)
    fields = [f for f, t in ros_types.message_class("twm_msgs/msg/MotorState").get_fields_and_field_types().items()
              if t == "double"]
    for t in sorted(recorded):
        a, b = recorded[t], again[t]
        for f in fields:
            x, y = getattr(a, f), getattr(b, f)
            same = (math.isnan(x) and math.isnan(y)) or math.isclose(x, y, rel_tol=1e-6, abs_tol=1e-12)
            assert same, f"MotorState.{f} at t = {t / 1e9:.2f} s: recorded {x!r}, now {y!r}; {REGENERATE}"
        np.testing.assert_allclose(a.stator_modal, b.stator_modal, rtol=1e-6, atol=1e-15, err_msg=REGENERATE)
        assert a.solver_status == b.solver_status, REGENERATE


def test_running_the_example_scenario_again_gives_the_bag_s_states(tmp_path):
    """The bag is a run of today's code: the scenario run again (in the engine) gives back its states."""
    result = Engine(scenario.load("example"), run_dir=tmp_path / "again").run()
    _same_states(_states(EXAMPLE), _states(result.bag))


@pytest.mark.ros
def test_replaying_the_example_driver_commands_into_fresh_nodes_reproduces_its_states(tmp_path):
    """The bag's DriverCommands (and scenario changes) go into fresh nodes exactly as recorded: the nodes give
    back its states."""
    result = Resimulation(EXAMPLE, run_dir=tmp_path / "resim").run()
    with Bag(EXAMPLE) as a, Bag(result.bag) as b:
        sent = [plain(m) for _, m in a.decoded(["/twm/driver_command"])]
        fed = [plain(m) for _, m in b.decoded(["/twm/driver_command"])]
    assert fed == sent
    _same_states(_states(EXAMPLE), _states(result.bag))


def test_example_bag_converts_to_a_recording_the_viewer_draws(tmp_path):
    rrd = tmp_path / "example.rrd"
    counts = convert(EXAMPLE, rrd)
    assert counts["twm_msgs/msg/MotorState"] >= 600
    rows = read_rrd(rrd)
    assert rows["/speed/motor"] >= 600 and rows["/frequency/resonance_estimate"] > 0
    assert rows["/wave3d/stator"] >= 6 * 25 - 2
    assert rows["/log/scenario"] >= 3  # the scenario's events
    png = tmp_path / "example.png"
    screenshot(rrd, png, at=5.0)
    from matplotlib import image as mpimg

    img = mpimg.imread(str(png))[..., :3]
    assert img.std() > 0.02, "the screenshot of the example recording is blank"
