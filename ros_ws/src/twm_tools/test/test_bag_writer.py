"""The bag writer: rosbag2 layout, MCAP ros2 profile details, two independent readers, crash safety, repair.

No ROS graph here (messages are serialised with rclpy.serialization, which needs no context).
"""

import os
import shutil
import subprocess
import sys

import pytest
import yaml
from mcap.reader import make_reader
from mcap.records import Chunk, MessageIndex
from mcap.stream_reader import StreamReader
from rclpy.serialization import serialize_message
from twm_bag_compare import by_topic, plain, read_both
from twm_tools_peer import PERIOD, T0, TOPICS, expected

from twm_interface import ros_types
from twm_tools.bag_reader import Bag, BagError
from twm_tools.bag_writer import BagWriter, qos_profile, repair, salvage

N = 300


def write_bag(path, n=N, close=True, **options):
    """Every peer topic, n messages each, log time = header stamp; returns the writer."""
    writer = BagWriter(path, custom_data={"scenario": "unit", "preset": "usr60"}, **options)
    for topic, cls in TOPICS.items():
        qos = [qos_profile(depth=7, durability="transient_local")] if topic == "/diagnostics" else None
        writer.add_topic(topic, ros_types.type_name_of(cls), offered_qos_profiles=qos)
    for i in range(n):
        for topic in TOPICS:
            writer.write(topic, serialize_message(expected(topic, i)), T0 + i * PERIOD)
    if close:
        writer.close()
    return writer


@pytest.fixture(scope="module")
def bag(tmp_path_factory):
    path = tmp_path_factory.mktemp("bags") / "unit"
    write_bag(path, chunk_size=64 * 1024)
    return path


def test_directory_layout_and_metadata_yaml_version_9(bag):
    assert sorted(p.name for p in bag.iterdir()) == ["metadata.yaml", "unit_0.mcap"]
    info = yaml.safe_load((bag / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    assert info["version"] == 9
    assert info["storage_identifier"] == "mcap"
    assert info["relative_file_paths"] == ["unit_0.mcap"]
    assert info["message_count"] == N * len(TOPICS)
    assert info["starting_time"]["nanoseconds_since_epoch"] == T0
    assert info["duration"]["nanoseconds"] == (N - 1) * PERIOD
    assert info["files"][0]["message_count"] == N * len(TOPICS)
    assert info["custom_data"] == {"scenario": "unit", "preset": "usr60"}
    assert info["ros_distro"] == "kilted"
    topics = {t["topic_metadata"]["name"]: t for t in info["topics_with_message_count"]}
    assert set(topics) == set(TOPICS)
    for name, entry in topics.items():
        meta = entry["topic_metadata"]
        assert entry["message_count"] == N
        assert meta["serialization_format"] == "cdr"
        assert meta["type"] == ros_types.type_name_of(TOPICS[name])
        assert meta["type_description_hash"] == ros_types.type_hash(meta["type"])
        assert meta["type_description_hash"].startswith("RIHS01_")
        assert isinstance(meta["offered_qos_profiles"], list), "v9 writes the QoS profiles as a YAML list"
    diag_qos = topics["/diagnostics"]["topic_metadata"]["offered_qos_profiles"]
    assert diag_qos[0]["durability"] == "transient_local" and diag_qos[0]["depth"] == 7
    assert diag_qos[0]["deadline"] == {"sec": 9223372036, "nsec": 854775807}


def test_mcap_is_ros2_profile_with_complete_schemas_qos_and_hashes(bag):
    with open(bag / "unit_0.mcap", "rb") as fh:
        reader = make_reader(fh)
        assert reader.get_header().profile == "ros2"
        summary = reader.get_summary()
    schemas = {s.name: s for s in summary.schemas.values()}
    assert set(schemas) == {ros_types.type_name_of(c) for c in TOPICS.values()}
    for name, schema in schemas.items():
        assert schema.encoding == "ros2msg"
        text = schema.data.decode()
        # the .msg text first, then every dependency after a line of 80 '=' and "MSG: pkg/Type"
        pkg, _, base = name.split("/")
        assert text.startswith(ros_types._interface_file(name, ".msg").read_text().rstrip("\n"))
        for dep in ros_types.dependencies(name):
            dpkg, _, dbase = dep.split("/")
            assert f"{'=' * 80}\nMSG: {dpkg}/{dbase}\n" in text, f"{name} lacks {dep}"
    assert "MSG: std_msgs/Header" in schemas["twm_msgs/msg/MotorState"].data.decode()
    assert "MSG: builtin_interfaces/Time" in schemas["twm_msgs/msg/MotorState"].data.decode()
    assert "MSG: diagnostic_msgs/KeyValue" in schemas["diagnostic_msgs/msg/DiagnosticArray"].data.decode()
    for channel in summary.channels.values():
        assert channel.message_encoding == "cdr"
        assert set(channel.metadata) == {"offered_qos_profiles", "topic_type_hash"}
        profiles = yaml.safe_load(channel.metadata["offered_qos_profiles"])
        assert profiles and profiles[0]["reliability"] == "reliable"
        assert channel.metadata["topic_type_hash"] == ros_types.type_hash(summary.schemas[channel.schema_id].name)
    assert summary.statistics.message_count == N * len(TOPICS)


def test_mcap_is_chunked_compressed_and_indexed(bag):
    with open(bag / "unit_0.mcap", "rb") as fh:
        summary = make_reader(fh).get_summary()
    assert len(summary.chunk_indexes) > 3, "64 KiB chunks: a 300-row bag needs several"
    for index in summary.chunk_indexes:
        assert index.compression == "zstd"
        assert set(index.message_index_offsets) <= set(summary.channels)
        assert index.message_index_offsets
    with open(bag / "unit_0.mcap", "rb") as fh:
        records = list(StreamReader(fh, emit_chunks=True).records)
    assert sum(isinstance(r, Chunk) for r in records) == len(summary.chunk_indexes)
    assert any(isinstance(r, MessageIndex) for r in records)
    metadata = list(make_reader(open(bag / "unit_0.mcap", "rb")).iter_metadata())
    rosbag2 = [m for m in metadata if m.name == "rosbag2"]
    assert rosbag2 and yaml.safe_load(rosbag2[0].metadata["serialized_metadata"])["version"] == 9


def test_two_independent_readers_agree_with_what_was_written(bag):
    records = read_both(bag)  # rosbags and mcap-ros2-support, compared message by message
    got = by_topic(records)
    assert set(got) == set(TOPICS)
    for topic in TOPICS:
        want = [plain(expected(topic, i)) for i in range(N)]
        want = [{k: v for k, v in m.items()} for m in want]
        assert len(got[topic]) == N
        for i, (g, w) in enumerate(zip(got[topic], want, strict=True)):
            assert g == w, f"{topic}[{i}]: read {g}\n wrote {w}"
    times = [ts for _, _, ts, _ in records]
    assert times == sorted(times)


def test_bag_reader_decodes_with_the_installed_types(bag):
    with Bag(bag) as b:
        assert b.message_count == N * len(TOPICS)
        assert b.topics["/twm/motor_state"].message_count == N
        assert b.custom_data["scenario"] == "unit"
        states = [m for _, m in b.decoded(["/twm/motor_state"])]
        assert [plain(s) for s in states] == [plain(expected("/twm/motor_state", i)) for i in range(N)]
        assert "twm_msgs/msg/MotorState" in b.info()


def test_writer_refuses_a_non_empty_directory(tmp_path):
    (tmp_path / "x").mkdir()
    (tmp_path / "x" / "file").write_text("")
    with pytest.raises(FileExistsError):
        BagWriter(tmp_path / "x")


def test_metadata_yaml_follows_completed_chunks_while_recording(tmp_path):
    clock = [0.0]
    writer = BagWriter(tmp_path / "live", chunk_size=1 << 30, chunk_interval=1.0, clock=lambda: clock[0])
    writer.add_topic("/twm/motor_state", "twm_msgs/msg/MotorState")

    def on_disk():
        info = yaml.safe_load((tmp_path / "live" / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
        return info["message_count"]

    assert on_disk() == 0
    for i in range(10):
        writer.write("/twm/motor_state", serialize_message(expected("/twm/motor_state", i)), T0 + i * PERIOD)
    assert on_disk() == 0 and writer.chunks_written == 0  # the chunk is still open
    clock[0] = 1.5
    writer.maybe_flush()  # the chunk is older than chunk_interval: closed, written, metadata updated
    assert writer.chunks_written == 1 and on_disk() == 10
    writer.close()
    assert on_disk() == 10


def _kill_mid_recording(path, n_before, n_after):
    """A child process writes n_before messages (then a flush: one complete chunk), n_after more (an open
    chunk), and dies by SIGKILL without closing anything."""
    code = f"""
import os, signal, sys
sys.path.insert(0, {str(os.path.dirname(__file__))!r})
from rclpy.serialization import serialize_message
from twm_tools_peer import expected, T0, PERIOD
from twm_tools.bag_writer import BagWriter
w = BagWriter({str(path)!r}, chunk_size=16 * 1024, chunk_interval=1e9)
w.add_topic("/twm/motor_state", "twm_msgs/msg/MotorState")
for i in range({n_before} + {n_after}):
    if i == {n_before}:
        w.flush()
    w.write("/twm/motor_state", serialize_message(expected("/twm/motor_state", i)), T0 + i * PERIOD)
print(w.chunks_written, flush=True)
os.kill(os.getpid(), signal.SIGKILL)
"""
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert r.returncode == -9, r.stderr
    return int(r.stdout.split()[0])


def test_sigkill_loses_at_most_the_open_chunk_and_repair_recovers_the_rest(tmp_path):
    bag = tmp_path / "killed"
    chunks = _kill_mid_recording(bag, 500, 37)
    assert chunks >= 2
    with pytest.raises(BagError, match="twm bag repair"):
        Bag(bag)
    found = salvage(bag / "killed_0.mcap")
    assert not found.complete
    meta = yaml.safe_load((bag / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    flushed = meta["message_count"]
    assert 500 <= flushed <= 537 and len(found.messages) == flushed  # every completed chunk is readable
    report = repair(bag)
    assert report.messages == flushed and not report.was_complete
    assert (bag / "killed_0.mcap.orig").is_file()
    records = read_both(bag)
    got = by_topic(records)["/twm/motor_state"]
    assert got == [plain(expected("/twm/motor_state", i)) for i in range(flushed)]  # a gap-free prefix
    meta = yaml.safe_load((bag / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    assert meta["message_count"] == flushed and meta["version"] == 9
    with Bag(bag) as b:
        assert b.message_count == flushed


@pytest.mark.parametrize("cut", [0.3, 0.55, 0.8, 0.999])
def test_repair_of_a_file_cut_anywhere_keeps_every_complete_chunk(tmp_path, cut):
    whole = tmp_path / "whole"
    write_bag(whole, n=200, chunk_size=8 * 1024)
    with open(whole / "whole_0.mcap", "rb") as fh:
        indexes = make_reader(fh).get_summary().chunk_indexes
    chunk_ends = [(i.chunk_start_offset + i.chunk_length, i.message_end_time) for i in indexes]
    data = (whole / "whole_0.mcap").read_bytes()
    size = int(len(data) * cut)
    (whole / "whole_0.mcap").write_bytes(data[:size])
    report = repair(whole, backup=False)
    complete = [end for end, _ in chunk_ends if end <= size]
    assert report.chunks_read == len(complete)
    records = read_both(whole)
    for topic, msgs in by_topic(records).items():
        assert msgs == [plain(expected(topic, i)) for i in range(len(msgs))], f"{topic}: not a gap-free prefix"
    assert len(records) == report.messages


def test_repair_of_a_complete_bag_changes_no_message(bag, tmp_path):
    copy = tmp_path / "copy"
    shutil.copytree(bag, copy)
    before = read_both(copy)
    report = repair(copy)
    assert report.was_complete and report.messages == len(before)
    assert read_both(copy) == before
    meta = yaml.safe_load((copy / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    assert meta["custom_data"] == {"scenario": "unit", "preset": "usr60"}
