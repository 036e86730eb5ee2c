"""The recorder against real publishers: in-process, and as the twm_recorder node stopped by SIGINT/SIGTERM
(nothing received is lost) or killed by SIGKILL (repair recovers every completed chunk).

Every bag is read back with rosbags and mcap-ros2-support and compared message by message, and with what
the publisher sent (a pure function of the index, tests/twm_tools_peer.py).
"""

import os
import pathlib
import shutil
import signal
import subprocess
import sys
import time

import pytest
import rclpy
import yaml
from rclpy.executors import SingleThreadedExecutor
from twm_bag_compare import by_topic, plain, read_both
from twm_tools_peer import TOPICS, expected

from twm_tools.bag_reader import Bag, BagError
from twm_tools.bag_writer import repair
from twm_tools.recorder import Recorder

pytestmark = pytest.mark.ros

PEER = pathlib.Path(__file__).with_name("twm_tools_peer.py")
DISCOVERY_TIMEOUT = 30.0


def recorder_exe():
    exe = shutil.which("twm_recorder", path=os.path.dirname(sys.executable))
    if exe is None:
        from ament_index_python.packages import get_package_prefix

        exe = shutil.which("twm_recorder", path=os.path.join(get_package_prefix("twm_tools"), "lib", "twm_tools"))
    assert exe, "the twm_recorder executable is not installed"
    return exe


class Proc:
    """A child process with stdout lines readable with a timeout (stderr to a file)."""

    def __init__(self, argv, tmp_path, name):
        self.err_path = tmp_path / f"{name}.stderr"
        self.out_path = tmp_path / f"{name}.stdout"
        self.proc = subprocess.Popen(
            argv, stdin=subprocess.PIPE, stdout=open(self.out_path, "w"), stderr=open(self.err_path, "w"), text=True
        )

    def wait_for_line(self, predicate, timeout, what):
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            lines = self.out_path.read_text().splitlines()
            if any(predicate(line) for line in lines):
                return lines
            if self.proc.poll() is not None:
                break
            time.sleep(0.05)
        pytest.fail(f"timed out waiting for {what}; exit {self.proc.poll()}\n{self.out_path.read_text()}\n"
                    f"{self.err_path.read_text()}")

    def stop(self):
        if self.proc.poll() is None:
            try:
                self.proc.stdin.close()
                self.proc.wait(timeout=15)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait()


@pytest.fixture
def context():
    ctx = rclpy.Context()
    rclpy.init(context=ctx)
    yield ctx
    rclpy.shutdown(context=ctx)


def test_in_process_recorder_records_twm_topics_only(context, tmp_path):
    pub_node = rclpy.create_node("rec_test_pub", context=context)
    rec_node = rclpy.create_node("rec_test_rec", context=context)
    executor = SingleThreadedExecutor(context=context)
    executor.add_node(pub_node)
    executor.add_node(rec_node)
    from std_msgs.msg import String

    pubs = {t: pub_node.create_publisher(cls, t, 10) for t, cls in TOPICS.items()}
    other = pub_node.create_publisher(String, "/not_twm", 10)
    recorder = Recorder(rec_node, tmp_path / "inproc", discovery_period=0.1)
    deadline = time.monotonic() + DISCOVERY_TIMEOUT
    while set(recorder.topics) != set(TOPICS) or not all(p.get_subscription_count() for p in pubs.values()):
        assert time.monotonic() < deadline, f"recorder subscribed only {recorder.topics}"
        executor.spin_once(timeout_sec=0.05)
    n = 50
    for i in range(n):
        for t, p in pubs.items():
            p.publish(expected(t, i))
        other.publish(String(data="x"))
        executor.spin_once(timeout_sec=0.0)
    deadline = time.monotonic() + 10
    while recorder.message_count < n * len(TOPICS) and time.monotonic() < deadline:
        executor.spin_once(timeout_sec=0.02)
    recorder.close()
    assert "/not_twm" not in recorder.topics
    got = by_topic(read_both(tmp_path / "inproc"))
    assert set(got) == set(TOPICS)
    for t in TOPICS:
        assert got[t] == [plain(expected(t, i)) for i in range(n)], t
    meta = yaml.safe_load((tmp_path / "inproc" / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    qos = {x["topic_metadata"]["name"]: x["topic_metadata"]["offered_qos_profiles"] for x in meta["topics_with_message_count"]}
    assert qos["/twm/motor_state"][0]["reliability"] == "reliable"  # the publisher's offered profile
    assert qos["/twm/motor_state"][0]["durability"] == "volatile"  # (DDS discovery carries no history/depth)
    executor.shutdown()
    pub_node.destroy_node()
    rec_node.destroy_node()


def test_header_time_source_uses_the_message_stamps(context, tmp_path):
    node = rclpy.create_node("rec_test_stamp", context=context)
    executor = SingleThreadedExecutor(context=context)
    executor.add_node(node)
    from rosgraph_msgs.msg import Clock
    from std_msgs.msg import Float64

    topic_types = {"/twm/motor_state": "twm_msgs/msg/MotorState", "/clock": "rosgraph_msgs/msg/Clock",
                   "/twm/load_torque": "std_msgs/msg/Float64"}
    recorder = Recorder(node, tmp_path / "stamps", topic_types=topic_types, time_source="header")
    pubs = {
        "/twm/motor_state": node.create_publisher(TOPICS["/twm/motor_state"], "/twm/motor_state", 10),
        "/clock": node.create_publisher(Clock, "/clock", 10),
        "/twm/load_torque": node.create_publisher(Float64, "/twm/load_torque", 10),
    }
    assert recorder.wait_for_publishers(list(topic_types), executor, DISCOVERY_TIMEOUT)
    for i in range(5):
        msg = expected("/twm/motor_state", i)
        pubs["/twm/motor_state"].publish(msg)
        clock = Clock()
        clock.clock = msg.header.stamp
        pubs["/clock"].publish(clock)
        pubs["/twm/load_torque"].publish(Float64(data=0.1))
    deadline = time.monotonic() + 10
    while recorder.message_count < 15 and time.monotonic() < deadline:
        executor.spin_once(timeout_sec=0.02)
    recorder.close()
    with Bag(tmp_path / "stamps") as bag:
        times = {}
        for raw in bag.messages():
            times.setdefault(raw.topic, []).append(raw.log_time)
    stamps = [expected("/twm/motor_state", i).header.stamp for i in range(5)]
    want = [s.sec * 10**9 + s.nanosec for s in stamps]
    assert times["/twm/motor_state"] == want
    assert times["/clock"] == want
    assert all(t > 0 and t not in want for t in times["/twm/load_torque"])  # no stamp: receive time
    executor.shutdown()
    node.destroy_node()


def start_recorder(tmp_path, name, *extra):
    rec = Proc([recorder_exe(), "-o", str(tmp_path / name), "--chunk-interval", "0.2", *extra], tmp_path, name)
    rec.wait_for_line(lambda line: line.startswith("Recording to"), 30, "the recorder to start")
    return rec


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM])
def test_recorder_node_loses_nothing_on_sigint_and_sigterm(tmp_path, sig):
    n = 200
    rec = start_recorder(tmp_path, "sig")
    peer = Proc([sys.executable, str(PEER), str(n), "400"], tmp_path, "peer")
    try:
        peer.wait_for_line(lambda line: line == "DONE", 60, "the peer to publish and be acknowledged")
        rec.proc.send_signal(sig)
        assert rec.proc.wait(timeout=30) == 0, rec.err_path.read_text()
    finally:
        peer.stop()
        rec.stop()
    out = rec.out_path.read_text()
    assert f"Recorded {n * len(TOPICS)} messages" in out, out
    got = by_topic(read_both(tmp_path / "sig"))
    for t in TOPICS:
        assert got[t] == [plain(expected(t, i)) for i in range(n)], t
    with Bag(tmp_path / "sig") as bag:
        assert bag.message_count == n * len(TOPICS)


def test_recorder_node_killed_is_recoverable_up_to_the_last_chunk(tmp_path):
    rec = start_recorder(tmp_path, "kill")
    peer = Proc([sys.executable, str(PEER), "0", "200"], tmp_path, "peer")
    try:
        rec.wait_for_line(lambda line: "/twm/motor_state" in line, DISCOVERY_TIMEOUT, "the recorder to subscribe")
        bag = tmp_path / "kill"

        def flushed():
            return yaml.safe_load((bag / "metadata.yaml").read_text())["rosbag2_bagfile_information"]["message_count"]

        deadline = time.monotonic() + 30
        while flushed() < 600:  # a few completed chunks
            assert time.monotonic() < deadline, "the recorder wrote no completed chunk"
            time.sleep(0.1)
        time.sleep(0.1)
        rec.proc.send_signal(signal.SIGKILL)
        rec.proc.wait(timeout=10)
    finally:
        peer.stop()
        rec.stop()
    listed = flushed()
    with pytest.raises(BagError):
        Bag(bag)
    report = repair(bag)
    assert report.messages >= listed, "a chunk that metadata.yaml listed was lost"
    got = by_topic(read_both(bag))
    for t, msgs in got.items():
        first = int(msgs[0]["header"]["frame_id"][1:])  # the peer may have started before the subscription
        assert msgs == [plain(expected(t, first + k)) for k in range(len(msgs))], f"{t}: gap in the recovered data"
    with Bag(bag) as b:
        assert b.message_count == report.messages
