"""Rerun: bag -> .rrd conversion read back programmatically (rerun.chunk.RrdReader), integer-ns timelines, the
traveling-wave display, the real viewer's headless screenshot (not blank, plots drawn) and the live view."""

import math
import pathlib
import subprocess
import sys
import time

import numpy as np
import pytest
import rclpy
import rerun as rr
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from matplotlib import image as mpimg
from rclpy.executors import SingleThreadedExecutor
from rclpy.serialization import serialize_message
from rerun.chunk import RrdReader
from twm_command import twm_executable
from twm_tools_peer import PERIOD, T0, TOPICS, expected

from twm_interface import ros_types
from twm_tools.bag_writer import BagWriter
from twm_tools.rerun_view import SERIES, LiveView, RerunLogger, blueprint, convert, read_rrd, screenshot, screenshot_cli

N = 400  # 4 s at 100 Hz


@pytest.fixture(scope="module")
def bag(tmp_path_factory):
    path = tmp_path_factory.mktemp("rr") / "run"
    with BagWriter(path, custom_data={"preset": "usr60"}) as writer:
        for topic, cls in TOPICS.items():
            writer.add_topic(topic, ros_types.type_name_of(cls))
        for i in range(N):
            for topic in TOPICS:
                writer.write(topic, serialize_message(expected(topic, i)), T0 + i * PERIOD)
    return path


@pytest.fixture(scope="module")
def rrd(bag):
    out = bag.parent / "run.rrd"
    counts = convert(bag, out)
    assert counts["twm_msgs/msg/MotorState"] == N
    return out


def finite_count(topic, field_getter):
    return sum(math.isfinite(float(field_getter(expected(topic, i)))) for i in range(N))


def test_rrd_reads_back_with_every_series_and_view_content(rrd):
    rows = read_rrd(rrd)
    topic_of = {ros_types.type_name_of(cls): t for t, cls in TOPICS.items()}
    for type_name, series_list in SERIES.items():
        if type_name not in topic_of:
            continue
        for series in series_list:
            want = finite_count(topic_of[type_name], series.get)
            assert rows.get("/" + series.entity, 0) == want, f"/{series.entity}: {rows.get('/' + series.entity)} != {want}"
    assert rows["/speed/measured"] < N  # NaN (no encoder) samples are left out, not drawn as 0
    assert rows["/wave3d/stator"] == rows["/wave3d/rotor"] == rows["/wave3d/rotor_marks"]
    assert rows["/wave3d/stator"] == pytest.approx(N * PERIOD / 1e9 * 25, abs=2)  # 25 Hz frames of motor time
    assert rows["/driver_state/state"] == N  # the peer changes state every message
    assert rows["/log/diagnostics"] > 0 and rows["/log/driver"] > 0


def test_timelines_are_integer_nanoseconds_from_header_stamps(rrd):
    for chunk in RrdReader(str(rrd)).stream():
        if chunk.entity_path != "/speed/motor" or chunk.is_static:
            continue
        batch = chunk.to_record_batch()
        assert str(batch.column("time").type) == "duration[ns]"
        assert str(batch.column("stamp").type) == "timestamp[ns]"
        time_ns = batch.column("time").cast("int64").to_pylist()
        stamp_ns = batch.column("stamp").cast("int64").to_pylist()
        assert time_ns == [i * PERIOD for i in range(N)]  # exact integers: stamp minus the first stamp
        assert stamp_ns == [T0 + i * PERIOD for i in range(N)]
        values = [v[0] for v in batch.column("Scalars:scalars").to_pylist()]
        assert values == [expected("/twm/motor_state", i).speed for i in range(N)]
        return
    pytest.fail("no /speed/motor data in the .rrd")


def test_forward_wave_travels_toward_plus_theta_and_is_scaled_to_the_amplitude():
    logger = RerunLogger(rr.RecordingStream("twm_test_wave"), n_points=720)
    a = 1e-6
    forward = [a, 0.0, 0.0, -a]  # Z_c = A, Z_s = -iA: w = A cos(phi - N theta) (DESIGN.md)
    w0 = logger.wave_shape(forward, 2e-6, 0.0)
    w1 = logger.wave_shape(forward, 2e-6, 0.1)
    assert np.max(np.abs(w0)) == pytest.approx(2e-6, rel=1e-6)  # normalised to MotorState.stator_amplitude
    th = logger.theta
    np.testing.assert_allclose(w0, 2e-6 * np.cos(-9 * th), atol=1e-12)
    crest0 = th[np.argmax(w0[: len(th) // 9])]
    crest1 = th[np.argmax(w1[: len(th) // 9])]
    assert crest1 > crest0  # the crest moved toward +theta as the phase advanced
    standing = logger.wave_shape([a, 0.0, 0.0, 0.0], 1e-6, 0.0)
    assert np.max(np.abs(standing)) == pytest.approx(1e-6, rel=1e-6)
    np.testing.assert_allclose(logger.wave_shape([a, 0, 0, 0], 1e-6, math.pi / 2), 0.0, atol=1e-15)  # a node in time
    assert not np.any(logger.wave_shape([0, 0, 0, 0], 1e-6, 0.0))


def test_blueprint_has_the_motor_views():
    bp = blueprint()
    assert bp is not None  # constructing it validates every view and container


ROBOT_JOINTS = {"a": "shoulder", "b": "elbow"}  # motor -> joint


@pytest.fixture(scope="module")
def robot_rrd(tmp_path_factory):
    """A bag of two motors in /twm/a/ and /twm/b/ and their joints' topics, converted."""
    path = tmp_path_factory.mktemp("rr_robot") / "run"
    joints = list(ROBOT_JOINTS.values())
    with BagWriter(path) as writer:
        for motor in ROBOT_JOINTS:
            for topic, cls in TOPICS.items():
                if topic.startswith("/twm/"):
                    writer.add_topic(topic.replace("/twm/", f"/twm/{motor}/"), ros_types.type_name_of(cls))
        for topic in ("/twm/joints/ground_truth", "/robot_joint_states"):
            writer.add_topic(topic, "sensor_msgs/msg/JointState")
        writer.add_topic("/twm/joints/status", "diagnostic_msgs/msg/DiagnosticArray")
        for i in range(N):
            t = T0 + i * PERIOD
            for motor in ROBOT_JOINTS:
                for topic in TOPICS:
                    if topic.startswith("/twm/"):
                        writer.write(topic.replace("/twm/", f"/twm/{motor}/"), serialize_message(expected(topic, i)), t)
            state = expected("/twm/joint_states", i)
            state.name, state.position, state.velocity, state.effort = joints, [0.1 * i, -0.1 * i], [1.0, -1.0], [2.0, 3.0]
            for topic in ("/twm/joints/ground_truth", "/robot_joint_states"):
                writer.write(topic, serialize_message(state), t)
            status = DiagnosticArray(header=state.header, status=[
                DiagnosticStatus(name=joint, hardware_id=motor, message="m",
                                 values=[KeyValue(key="state", value="holding" if i < N // 2 else "tracking")])
                for motor, joint in ROBOT_JOINTS.items()])
            writer.write("/twm/joints/status", serialize_message(status), t)
    out = path.parent / "run.rrd"
    convert(path, out)
    return out


def test_several_motors_and_their_joints_each_get_their_entities_and_a_tab(robot_rrd):
    rows = read_rrd(robot_rrd)
    for motor, joint in ROBOT_JOINTS.items():
        assert rows[f"/motors/{motor}/speed/motor"] == N and rows[f"/motors/{motor}/temperature/sensor"] == N
        assert rows[f"/motors/{motor}/driver_state/state"] == N and rows[f"/motors/{motor}/wave3d/stator"] > 0
        for field in ("position", "velocity", "effort"):
            assert rows[f"/joints/{joint}/{field}/ground_truth"] == N and rows[f"/joints/{joint}/{field}/robot_joint_states"] == N
        assert rows[f"/joints/{joint}/status"] == 2  # holding, then tracking
    assert "/speed/motor" not in rows and not any("joint_states" in e and "/motors/" in e for e in rows)
    logger = RerunLogger(rr.RecordingStream("twm_test_groups"))
    for motor, joint in ROBOT_JOINTS.items():
        logger.add("twm_msgs/msg/MotorState", expected("/twm/motor_state", 0), 0, f"/twm/{motor}/motor_state")
        logger.add("diagnostic_msgs/msg/DiagnosticArray", DiagnosticArray(status=[
            DiagnosticStatus(name=joint, hardware_id=motor)]), 0, "/twm/joints/status")
    logger.add("twm_msgs/msg/MotorState", expected("/twm/motor_state", 0), 0, "/twm/c/motor_state")
    groups = logger.groups()
    assert groups == [("shoulder", "motors/a", "shoulder"), ("elbow", "motors/b", "elbow"), ("c", "motors/c", None)]
    tabs = blueprint(groups=groups).root_container.contents[0].contents
    assert [tab.name for tab in tabs] == ["shoulder", "elbow", "c"]  # one group per joint, then the lone motor
    origins = [view.origin for view in tabs[0].contents[0].contents]
    assert origins == ["/joints/shoulder/position", "/joints/shoulder/velocity", "/joints/shoulder/effort",
                       "/joints/shoulder/status"]
    assert tabs[0].contents[1].contents[0].origin == "/motors/a/speed"


def _image(path):
    img = mpimg.imread(str(path))
    return (img[..., :3] * 255).astype(np.uint8) if img.dtype != np.uint8 else img[..., :3]


def _near(img, rgb, tol=25):
    return int(np.sum(np.all(np.abs(img.astype(int) - np.array(rgb)) <= tol, axis=-1)))


def test_headless_viewer_screenshot_is_not_blank(rrd, tmp_path):
    png = tmp_path / "cli.png"
    screenshot_cli(rrd, png)  # rerun --headless FILE.rrd --screenshot-to PNG
    img = _image(png)
    assert img.shape[0] >= 600 and img.shape[1] >= 1000
    assert img.std() > 5.0, "the screenshot is one flat colour"
    assert len(np.unique(img.reshape(-1, 3), axis=0)) > 50, "the screenshot has almost no distinct colours"


def test_headless_viewer_draws_the_series(rrd, tmp_path):
    png = tmp_path / "full.png"
    screenshot(rrd, png)  # loaded and drawn, via the viewer's control API
    img = _image(png)
    assert img.std() > 5.0
    for series in (SERIES["twm_msgs/msg/MotorState"][0], SERIES["twm_msgs/msg/MotorState"][3]):  # speed, input power
        assert _near(img, series.color) > 200, f"no pixels of {series.name}'s colour {series.color}: plot not drawn"


@pytest.mark.ros
def test_live_view_logs_what_the_graph_publishes(tmp_path):
    ctx = rclpy.Context()
    rclpy.init(context=ctx)
    try:
        node = rclpy.create_node("live_view_test", context=ctx)
        executor = SingleThreadedExecutor(context=ctx)
        executor.add_node(node)
        rec = rr.RecordingStream("twm_live_test")
        out = tmp_path / "live.rrd"
        rec.set_sinks(rr.FileSink(str(out)), default_blueprint=blueprint())
        pubs = {t: node.create_publisher(cls, t, 10) for t, cls in TOPICS.items()}
        view = LiveView(node, rec, discovery_period=0.1)
        deadline = time.monotonic() + 30
        viewed = [p for t, p in pubs.items() if t != "/twm/joint_states"]  # JointState repeats MotorState: not viewed
        while not all(p.get_subscription_count() > 0 for p in viewed):
            assert time.monotonic() < deadline, "the live view did not subscribe to every twm topic"
            executor.spin_once(timeout_sec=0.05)
        n = 60
        for i in range(n):
            for t, p in pubs.items():
                p.publish(expected(t, i))
            executor.spin_once(timeout_sec=0.0)
        deadline = time.monotonic() + 10
        while sum(view.counts.values()) < n * len(viewed) and time.monotonic() < deadline:
            executor.spin_once(timeout_sec=0.02)
        view.close()
        rec.flush()
        rec.disconnect()
        executor.shutdown()
        node.destroy_node()
    finally:
        rclpy.shutdown(context=ctx)
    rows = read_rrd(out)
    assert rows["/speed/motor"] == n and rows["/temperature/sensor"] == n
    assert rows["/wave3d/stator"] >= 1


@pytest.mark.ros
def test_twm_view_live_streams_a_running_graph_to_a_connected_viewer(tmp_path):
    """`twm view --live --connect URL`: a headless Rerun viewer receives the graph's data while it runs."""
    from rerun.experimental import ViewerClient

    from twm_tools.rerun_view import _free_port, _viewer_executable

    port = _free_port()
    viewer = ViewerClient.spawn(headless=True, port=port, hide_welcome_screen=True, executable_path=_viewer_executable())
    peer = subprocess.Popen([sys.executable, str(pathlib.Path(__file__).with_name("twm_tools_peer.py")), "0", "100"],
                            stdin=subprocess.PIPE, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        twm = twm_executable()
        saved = tmp_path / "live.rrd"
        r = subprocess.run([twm, "view", "--live", "--connect", f"rerun+http://127.0.0.1:{port}/proxy",
                            "--save", str(saved), "--duration", "6"], capture_output=True, text=True, timeout=120)
        assert r.returncode == 0, r.stderr
        logged = int(r.stdout.split("Logged ")[1].split()[0])
        assert logged > 100, r.stdout
        deadline = time.monotonic() + 30
        entities, wanted = set(), {"/speed/motor", "/temperature/stator", "/wave3d/stator"}
        while time.monotonic() < deadline:  # until the viewer has taken in every entity asserted
            state = viewer.get_state()
            if state.recordings:
                schema = viewer.get_recording_schema(state.recordings[0].store_id, paths_only=True)
                entities = {e.entity_path for e in schema.entities}
                if wanted <= entities:
                    break
            time.sleep(0.2)
        assert wanted <= entities, sorted(entities)
        assert read_rrd(saved)["/speed/motor"] > 50  # and the same data in the saved file
    finally:
        peer.stdin.close()
        peer.wait(timeout=15)
        viewer.quit()
