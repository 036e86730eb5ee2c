"""Test helpers (not tests): read a bag with two independent readers and compare messages as plain data.

* ``rosbags`` (``rosbags.highlevel.AnyReader``, pure Python, learns the types from the embedded schemas and
  reads ``metadata.yaml``);
* ``mcap-ros2-support`` (``mcap.reader`` with ``mcap_ros2.decoder.DecoderFactory`` on the ``.mcap`` file: its
  own CDR decoder built from the embedded schemas).

``plain(msg)`` turns a message of either reader, or an rclpy message, into nested dicts/lists of Python
numbers and strings, so all three compare with ``==`` (NaN made comparable as the string "nan").
"""

import math
import pathlib

import numpy as np


def plain(value):
    if hasattr(value, "get_fields_and_field_types"):  # rclpy message (a `byte` field is a 1-byte bytes there)
        return {
            name: plain(getattr(value, name)[0] if ftype == "octet" else getattr(value, name))
            for name, ftype in value.get_fields_and_field_types().items()
        }
    if hasattr(value, "__dataclass_fields__"):  # rosbags message
        return {name: plain(getattr(value, name)) for name in value.__dataclass_fields__ if not name.startswith("__")}
    if hasattr(value, "__slots__") and hasattr(value, "_type"):  # mcap_ros2 dynamic message
        return {name: plain(getattr(value, name)) for name in value.__slots__}
    if isinstance(value, (bytes, bytearray)):
        return [int(b) for b in value]
    if isinstance(value, np.ndarray):
        return [plain(v) for v in value.tolist()]
    if isinstance(value, (list, tuple)) or type(value).__name__ == "array":
        return [plain(v) for v in value]
    if isinstance(value, (float, np.floating)):
        return "nan" if math.isnan(value) else float(value)
    if isinstance(value, (bool, np.bool_)):
        return bool(value)
    if isinstance(value, (int, np.integer)):
        return int(value)
    return value


def read_rosbags(bag_dir):
    """[(topic, msgtype, log_time, plain message)] in the order rosbags yields them (log time)."""
    from rosbags.highlevel import AnyReader

    out = []
    with AnyReader([pathlib.Path(bag_dir)]) as reader:
        for conn, timestamp, raw in reader.messages():
            msg = reader.deserialize(raw, conn.msgtype)
            out.append((conn.topic, conn.msgtype, timestamp, plain(msg)))
    return out


def read_mcap_ros2(mcap_path):
    from mcap.reader import make_reader
    from mcap_ros2.decoder import DecoderFactory

    out = []
    with open(mcap_path, "rb") as fh:
        reader = make_reader(fh, decoder_factories=[DecoderFactory()])
        for schema, channel, message, decoded in reader.iter_decoded_messages(log_time_order=True):
            out.append((channel.topic, schema.name, message.log_time, plain(decoded)))
    return out


def read_raw(mcap_path):
    """{topic: (schema name, schema text, [(log_time, CDR bytes)] sorted)} with ``mcap.reader``, undecoded."""
    from mcap.reader import make_reader

    out = {}
    with open(mcap_path, "rb") as fh:
        for schema, channel, message in make_reader(fh).iter_messages():
            entry = out.setdefault(channel.topic, (schema.name, schema.data, []))
            entry[2].append((message.log_time, message.data))
    return {topic: (name, text, sorted(records)) for topic, (name, text, records) in out.items()}


def same_cdr(a, b):
    """Whether two CDR serialisations hold the same message for certain without decoding them: equal bytes, or
    one the other plus a tail shorter than the 8-byte alignment (rclpy's buffer is rmw's size estimate: bytes
    after the message's end, which a decoder never reads). False means: decode to compare."""
    short, long_ = sorted((a, b), key=len)
    return a == b or (len(long_) - len(short) < 8 and long_.startswith(short))


def strip_constants(records):
    """rosbags keeps a message's constants as fields (``SOLVER_OK=0``); the others do not: drop upper-case keys."""

    def strip(v):
        if isinstance(v, dict):
            return {k: strip(x) for k, x in v.items() if not k.isupper()}
        if isinstance(v, list):
            return [strip(x) for x in v]
        return v

    return [(t, ty, ts, strip(m)) for t, ty, ts, m in records]


def read_both(bag_dir):
    """Both readers' records, checked identical message by message; returns them."""
    from twm_tools.bag_writer import find_mcap

    a = strip_constants(read_rosbags(bag_dir))
    b = strip_constants(read_mcap_ros2(find_mcap(bag_dir)))
    assert len(a) == len(b), f"rosbags read {len(a)} messages, mcap-ros2-support {len(b)}"
    key = lambda r: (r[2], r[0], repr(r[3]))  # noqa: E731 - both sorted by (time, topic): ties may differ in order
    for i, (x, y) in enumerate(zip(sorted(a, key=key), sorted(b, key=key), strict=True)):
        assert x == y, f"message {i} differs:\n rosbags:           {x}\n mcap-ros2-support: {y}"
    return a


def by_topic(records):
    out = {}
    for topic, _, _, msg in records:
        out.setdefault(topic, []).append(msg)
    return out
