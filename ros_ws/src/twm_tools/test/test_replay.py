"""Replay into a live graph: recorded timing, rate, start offset, topic selection, remapping, loop, /clock for
use_sim_time nodes, the /clock-following lockstep mode, and the `twm replay` command end to end."""

import subprocess
import time

import pytest
import rclpy
from rclpy.executors import SingleThreadedExecutor
from rclpy.parameter import Parameter
from rclpy.serialization import serialize_message
from rosgraph_msgs.msg import Clock
from twm_bag_compare import by_topic, plain, read_both
from twm_command import twm_executable
from twm_tools_peer import PERIOD, T0, TOPICS, expected

from twm_interface import ros_types
from twm_tools.bag_writer import BagWriter
from twm_tools.recorder import Recorder
from twm_tools.replay import Replayer, parse_remap

pytestmark = pytest.mark.ros

N = 40  # messages per topic, 10 ms apart: a 0.39 s bag
DISCOVERY_TIMEOUT = 30.0


@pytest.fixture(scope="module")
def bag(tmp_path_factory):
    path = tmp_path_factory.mktemp("replay") / "src"
    with BagWriter(path) as writer:
        for topic, cls in TOPICS.items():
            writer.add_topic(topic, ros_types.type_name_of(cls))
        for i in range(N):
            for topic in TOPICS:
                writer.write(topic, serialize_message(expected(topic, i)), T0 + i * PERIOD)
    return path


@pytest.fixture
def graph():
    ctx = rclpy.Context()
    rclpy.init(context=ctx)
    node = rclpy.create_node("replay_test", context=ctx)
    executor = SingleThreadedExecutor(context=ctx)
    executor.add_node(node)
    yield ctx, node, executor
    executor.shutdown()
    node.destroy_node()
    rclpy.shutdown(context=ctx)


def spin_until(executor, predicate, timeout, what):
    deadline = time.monotonic() + timeout
    while not predicate():
        assert time.monotonic() < deadline, f"timed out waiting for {what}"
        executor.spin_once(timeout_sec=0.01)


def listen(node, topic, cls):
    """The messages on ``topic`` as (the publisher's time of sending [s], message), in order of arrival."""
    got = []
    node.create_subscription(cls, topic, lambda m, info: got.append((info["source_timestamp"] * 1e-9, m)), 100)
    return got


def test_recorded_timing_rate_and_selection(graph, bag):
    _, node, executor = graph
    cls = TOPICS["/twm/motor_state"]
    got = listen(node, "/twm/motor_state", cls)
    others = listen(node, "/twm/driver_status", TOPICS["/twm/driver_status"])
    replayer = Replayer(node, bag, topics=["/twm/motor_state"], rate=2.0)
    assert replayer.wait_for_subscribers(executor, DISCOVERY_TIMEOUT)
    replayer.start()
    spin_until(executor, replayer.done.is_set, 20, "the replay to finish")
    spin_until(executor, lambda: len(got) == N, 10, "every message")
    replayer.close()
    assert [plain(m) for _, m in got] == [plain(expected("/twm/motor_state", i)) for i in range(N)]
    assert others == []  # not selected
    span = got[-1][0] - got[0][0]  # as sent: a stall of this process while taking them does not count
    want = (N - 1) * PERIOD / 1e9 / 2.0  # rate 2
    assert want * 0.8 < span < want * 1.6 + 0.05, f"replayed {N} messages in {span:.3f} s, recorded timing says {want:.3f} s"


def test_start_offset_remap_and_loop(graph, bag):
    _, node, executor = graph
    got = listen(node, "/elsewhere/temp", TOPICS["/twm/temperature"])
    replayer = Replayer(
        node, bag, topics=["/twm/temperature"], remap=parse_remap(["/twm/temperature:=/elsewhere/temp"]),
        start_offset=0.2, loop=True, rate=4.0,
    )
    assert replayer.wait_for_subscribers(executor, DISCOVERY_TIMEOUT)
    replayer.start()
    per_pass = N - 20  # the first 0.2 s (20 messages) are skipped
    spin_until(executor, lambda: len(got) >= 2 * per_pass + 1, 20, "the replay to loop")
    replayer.close()
    frames = [m.header.frame_id for _, m in got]
    assert frames[:per_pass] == [f"f{i}" for i in range(20, N)]
    assert frames[per_pass : 2 * per_pass] == frames[:per_pass]  # looped


def test_clock_drives_a_sim_time_node(graph, bag):
    ctx, node, executor = graph
    follower = rclpy.create_node(
        "sim_time_follower", context=ctx, parameter_overrides=[Parameter("use_sim_time", value=True)]
    )
    executor.add_node(follower)
    seen = []
    follower.create_subscription(
        TOPICS["/twm/joint_states"], "/twm/joint_states",
        lambda m: seen.append((follower.get_clock().now().nanoseconds, m)), 100,
    )
    clock_msgs = listen(node, "/clock", Clock)
    replayer = Replayer(node, bag, topics=["/twm/joint_states"], clock=True, clock_rate=200.0)
    spin_until(executor, lambda: replayer.clock_pub.get_subscription_count() >= 2, DISCOVERY_TIMEOUT, "/clock subscribers")
    assert replayer.wait_for_subscribers(executor, DISCOVERY_TIMEOUT)
    replayer.start()
    spin_until(executor, replayer.done.is_set, 20, "the replay to finish")
    spin_until(executor, lambda: len(seen) == N, 10, "every message")
    replayer.close()
    follower.destroy_node()
    ticks = [m.clock.sec * 10**9 + m.clock.nanosec for _, m in clock_msgs]
    assert ticks == sorted(ticks) and T0 <= ticks[0] and ticks[-1] <= T0 + (N - 1) * PERIOD
    assert len(ticks) > N  # a tick before each message plus the 200 Hz ticks in between
    # the follower's clock is the bag's: at or past the message's time (each tick goes out before its message;
    # a busy follower takes its messages late, on a newer tick) and never past the bag's last message
    for now, msg in seen:
        stamp = msg.header.stamp.sec * 10**9 + msg.header.stamp.nanosec
        assert stamp <= now <= T0 + (N - 1) * PERIOD, (stamp, now)


def test_follow_clock_publishes_what_is_stamped_up_to_each_tick(graph, bag):
    _, node, executor = graph
    got = listen(node, "/twm/driver_command", TOPICS["/twm/driver_command"])
    replayer = Replayer(node, bag, topics=["/twm/driver_command"], follow_clock=True)
    clock_pub = node.create_publisher(Clock, "/clock", 10)
    assert replayer.wait_for_subscribers(executor, DISCOVERY_TIMEOUT)
    spin_until(executor, lambda: clock_pub.get_subscription_count() > 0, DISCOVERY_TIMEOUT, "the replayer's /clock sub")
    for k in range(0, N, 5):  # a stepping model 5 periods per tick
        t = T0 + k * PERIOD
        clock = Clock()
        clock.clock.sec, clock.clock.nanosec = divmod(t, 10**9)
        clock_pub.publish(clock)
        spin_until(executor, lambda k=k: len(got) == k + 1, 10, f"the commands due at tick {k}")
        assert got[-1][1].header.frame_id == f"f{k}"
    assert not replayer.done.is_set() or N % 5 == 1
    replayer.close()
    assert [plain(m) for _, m in got] == [plain(expected("/twm/driver_command", i)) for i in range(len(got))]


def test_twm_replay_command_into_a_recorder_reproduces_the_bag(graph, bag, tmp_path):
    _, node, executor = graph
    recorder = Recorder(node, tmp_path / "copy", topic_types={t: ros_types.type_name_of(c) for t, c in TOPICS.items()},
                        time_source="header")
    twm = twm_executable()
    proc = subprocess.Popen(
        [twm, "replay", str(bag), "--rate", "5", "--wait-for-subscribers", "30", "--no-progress"],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
    )
    spin_until(executor, lambda: proc.poll() is not None and recorder.message_count == N * len(TOPICS), 60,
               "the replay to finish and reach the recorder")
    out, err = proc.communicate()
    assert proc.returncode == 0, err
    assert f"Published {N * len(TOPICS)} messages" in out
    recorder.close()
    original, copy = by_topic(read_both(bag)), by_topic(read_both(tmp_path / "copy"))
    assert copy == original


def test_replay_errors_are_clear(bag, tmp_path):
    twm = twm_executable()
    r = subprocess.run([twm, "replay", str(tmp_path / "nope")], capture_output=True, text=True, timeout=60)
    assert r.returncode == 2 and "no such bag" in r.stderr
    r = subprocess.run([twm, "replay", str(bag), "-t", "/twm/nothing"], capture_output=True, text=True, timeout=60)
    assert r.returncode == 2 and "not in the bag: /twm/nothing" in r.stderr
    r = subprocess.run([twm, "replay", str(bag), "-m", "/a"], capture_output=True, text=True, timeout=60)
    assert r.returncode == 2 and "OLD:=NEW" in r.stderr
