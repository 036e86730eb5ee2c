"""End-to-end smoke test: two processes exchange twm_msgs, sensor_msgs and diagnostic_msgs over FastDDS.

The peer (tests/twm_smoke_peer.py) runs in its own Python process from the same venv. Discovery between two
processes takes 0.05 s or ~2.7 s here, so every check waits for the graph (publisher/subscriber counts,
wait_for_service) with a timeout instead of sleeping a fixed time.
"""

import json
import math
import os
import pathlib
import subprocess
import sys
import time

import pytest
import rclpy
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from rclpy.executors import SingleThreadedExecutor
from sensor_msgs.msg import JointState

from twm_msgs.msg import DriveCommand, DriverCommand
from twm_msgs.srv import SetLoad

pytestmark = pytest.mark.ros

PEER = pathlib.Path(__file__).with_name("twm_smoke_peer.py")
DISCOVERY_TIMEOUT = 20.0  # s; the slow discovery case is ~2.7 s
MESSAGE_TIMEOUT = 10.0  # s after discovery


@pytest.fixture(scope="module")
def peer(tmp_path_factory):
    stderr_path = tmp_path_factory.mktemp("peer") / "stderr.txt"
    with open(stderr_path, "w") as stderr:  # a file, not a pipe: a chatty peer can never block on it
        proc = subprocess.Popen(
            [sys.executable, str(PEER)], stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=stderr, text=True
        )
    line = proc.stdout.readline()
    if line.strip() != "READY":
        proc.kill()
        proc.wait(timeout=10)
        pytest.fail(f"peer did not start (exit {proc.returncode}): {line!r}\n{stderr_path.read_text()}")
    yield proc
    proc.stdin.close()  # the peer shuts down when its stdin closes
    try:
        proc.wait(timeout=15)
    except subprocess.TimeoutExpired:
        proc.kill()
        proc.wait()
        pytest.fail("peer did not exit within 15 s of its stdin closing")
    assert proc.returncode == 0, stderr_path.read_text()


@pytest.fixture(scope="module")
def node(peer):
    context = rclpy.Context()
    rclpy.init(context=context)
    n = rclpy.create_node("twm_smoke_test", context=context)
    executor = SingleThreadedExecutor(context=context)
    executor.add_node(n)
    n.executor_for_test = executor
    yield n
    executor.shutdown()
    n.destroy_node()
    rclpy.shutdown(context=context)


def spin_until(node, predicate, timeout, what):
    deadline = time.monotonic() + timeout
    while not predicate():
        if time.monotonic() > deadline:
            pytest.fail(f"timed out after {timeout} s waiting for {what}")
        node.executor_for_test.spin_once(timeout_sec=0.02)


def receive_one(node, msg_type, topic):
    """Subscribe, wait for discovery of the peer's publisher, then for one message."""
    received = []
    sub = node.create_subscription(msg_type, topic, received.append, 10)
    try:
        spin_until(node, lambda: node.count_publishers(topic) > 0, DISCOVERY_TIMEOUT, f"a publisher on {topic}")
        spin_until(node, lambda: received, MESSAGE_TIMEOUT, f"a message on {topic}")
    finally:
        node.destroy_subscription(sub)
    return received[0]


def test_peer_is_another_process(peer):
    assert peer.pid != os.getpid()
    assert peer.poll() is None


def test_drive_command_round_trips_field_by_field(node):
    msg = receive_one(node, DriveCommand, "/twm/drive_command")
    assert msg.enable is True
    assert msg.amplitude_a == 150.0
    assert msg.amplitude_b == 149.25
    assert msg.frequency == 40_812.5
    assert msg.phase_b == math.pi / 2
    assert list(msg.harmonic_orders) == [3, 5]
    assert list(msg.harmonic_amplitude_a) == [12.5, 3.25]
    assert list(msg.harmonic_phase_a) == [0.1, -0.2]
    assert list(msg.harmonic_amplitude_b) == [12.0, 3.0]
    assert list(msg.harmonic_phase_b) == [1.6707963267948966, -1.7707963267948965]
    assert msg.header.frame_id.startswith("smoke-")
    assert msg.header.stamp.sec > 0


def test_set_load_service_round_trips(node):
    client = node.create_client(SetLoad, "/twm/set_load")
    try:
        spin_until(node, lambda: client.service_is_ready(), DISCOVERY_TIMEOUT, "the /twm/set_load service")
        request = SetLoad.Request(
            constant_torque=0.25, viscous=0.01, stiffness=0.5, spring_zero=-1.5, use_topic=True, inertia=2e-5
        )
        future = client.call_async(request)
        spin_until(node, future.done, MESSAGE_TIMEOUT, "the SetLoad response")
        response = future.result()
        assert response.success is True
        assert json.loads(response.message) == {
            "constant_torque": 0.25,
            "viscous": 0.01,
            "stiffness": 0.5,
            "spring_zero": -1.5,
            "use_topic": True,
            "inertia": 2e-5,
        }
        future = client.call_async(SetLoad.Request(viscous=-1.0))
        spin_until(node, future.done, MESSAGE_TIMEOUT, "the second SetLoad response")
        assert future.result().success is False
    finally:
        node.destroy_client(client)


def test_driver_command_goes_out_and_comes_back(node):
    """This process publishes, the peer echoes: the test's own publications cross the process boundary too."""
    echoed = []
    pub = node.create_publisher(DriverCommand, "/twm/driver_command", 10)
    sub = node.create_subscription(DriverCommand, "/twm/driver_command_echo", echoed.append, 10)
    try:
        spin_until(node, lambda: pub.get_subscription_count() > 0, DISCOVERY_TIMEOUT, "the peer's subscription")
        spin_until(node, lambda: node.count_publishers("/twm/driver_command_echo") > 0, DISCOVERY_TIMEOUT, "echo")
        cmd = DriverCommand(
            enable=True,
            direction=-1,
            speed_setpoint=12.5,
            tracking_mode=DriverCommand.TRACK_PHASE_LOCK,
            speed_mode=DriverCommand.SPEED_VIA_FREQUENCY,
            fixed_frequency=41_000.0,
        )
        deadline = time.monotonic() + MESSAGE_TIMEOUT
        while not echoed and time.monotonic() < deadline:  # republish: the echo path may still be matching
            pub.publish(cmd)
            for _ in range(10):
                node.executor_for_test.spin_once(timeout_sec=0.02)
        assert echoed, "no echo of the DriverCommand"
        got = echoed[0]
        assert (got.enable, got.direction, got.speed_setpoint) == (True, -1, 12.5)
        assert (got.tracking_mode, got.speed_mode, got.fixed_frequency) == (1, 1, 41_000.0)
    finally:
        node.destroy_publisher(pub)
        node.destroy_subscription(sub)


def test_joint_state_from_another_process(node):
    msg = receive_one(node, JointState, "/twm/joint_states")
    assert list(msg.name) == ["usr60_shaft"]
    assert list(msg.position) == [1.25]
    assert list(msg.velocity) == [-6.5]
    assert list(msg.effort) == [0.125]


def test_diagnostic_array_from_another_process(node):
    msg = receive_one(node, DiagnosticArray, "/diagnostics")
    assert len(msg.status) == 1
    status = msg.status[0]
    # rclpy delivers the byte-typed `level` as bytes, not int.
    assert status.level == DiagnosticStatus.WARN == b"\x01"
    assert status.name == "twm_smoke_peer: driver"
    assert status.message == "sensor amplitude low"
    assert status.hardware_id == "usr60-emu"
    assert {kv.key: kv.value for kv in status.values} == {"sensor_amplitude": "1.5", "state": "tracking"}
