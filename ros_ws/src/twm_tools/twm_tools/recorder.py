"""Recorder: subscribes to chosen topics with raw (CDR) subscriptions and writes a rosbag2 bag.

Two ways to use it:

* in-process: ``Recorder(node, "runs/x")`` attaches subscriptions to an existing rclpy node (the scenario
  runner does this); ``recorder.close()`` finishes the bag;
* as a node: the ``twm_recorder`` executable and ``twm record`` (``main(argv)`` here), which stop cleanly on
  SIGINT, SIGTERM and SIGHUP: every message received is written and the bag is finished.

Topic selection: explicit names, a regular expression, or everything; by default twm's topics (everything
under ``/twm/`` and ``/diagnostics``). Topics are discovered from the graph every ``discovery_period``;
``topic_types`` pre-declares topics so their subscriptions exist before any publisher does. A topic's
channel is registered with its first message, with the QoS profiles its publishers offer then.

Time stamps (``time_source``): ``receive`` (as rosbag2: the node's clock when the message is taken; the
sim clock under ``use_sim_time``) or ``header`` (the message's ``header.stamp`` or ``Clock.clock`` when the
type has one, else the receive time): deterministic for headless stepping runs. There ``unique=True`` keeps
one copy of a message sent again unchanged with the same stamp (a stepping model re-publishes its outputs
while it waits, for a late peer; the driver answers such a repeat with its last update again), so the bag
holds what happened, once, whatever the timing of the run.
"""

from __future__ import annotations

import argparse
import re
import struct
import sys
import threading
import time

from rclpy.node import Node
from rclpy.utilities import remove_ros_args

from twm_interface import cdr, ros_types
from twm_tools import ros_qos
from twm_tools.bag_writer import BagWriter
from twm_tools.ros_session import ros_session

TWM_TOPICS_REGEX = r"^/twm/|^/diagnostics$"
HIDDEN_TOPICS = {"/rosout", "/parameter_events"}


def stamp_offset(type_name: str) -> int | None:
    """Byte offset of the leading time stamp in CDR data, if the type starts with a Header or a Time."""
    try:
        cls = ros_types.message_class(type_name)
    except ros_types.UnknownTypeError:
        return None
    fields = list(cls.get_fields_and_field_types().items())
    if fields and fields[0][1] in ("std_msgs/Header", "builtin_interfaces/Time"):
        return 4  # after the 4-byte CDR encapsulation header: int32 sec, uint32 nanosec
    return None


def cdr_stamp_ns(data: bytes, offset: int) -> int:
    sec, nsec = struct.unpack_from("<iI" if data[1] == 1 else ">iI", data, offset)
    return sec * 1_000_000_000 + nsec


class Recorder:
    """Record topics of the graph ``node`` sees into the bag directory ``path``."""

    def __init__(
        self,
        node: Node,
        path,
        *,
        topics: list[str] | None = None,
        regex: str | None = None,
        exclude: str | None = None,
        all_topics: bool = False,
        topic_types: dict[str, str] | None = None,
        time_source: str = "receive",
        discovery_period: float = 0.5,
        queue_depth: int = 1000,
        custom_data: dict | None = None,
        callback_group=None,
        unique: bool = False,
        **bag_options,
    ):
        if time_source not in ("receive", "header"):
            raise ValueError(f"time_source must be 'receive' or 'header', not {time_source!r}")
        self.node = node
        self.time_source = time_source
        self.unique = unique
        self.last_stamp: dict[str, int] = {}  # topic -> newest header stamp recorded [ns]
        self._at_last: dict[str, set] = {}  # topic -> the messages recorded at that stamp
        self.repeats = 0  # messages not recorded again (``unique``)
        self.queue_depth = queue_depth
        self.callback_group = callback_group
        self._explicit = set(topics or []) | set(topic_types or {})
        self._regex = None
        if not self._explicit and not all_topics:
            regex = regex or TWM_TOPICS_REGEX
        self._regex = re.compile(regex) if regex else None
        self._all = all_topics
        self._exclude = re.compile(exclude) if exclude else None
        self.writer = BagWriter(path, custom_data=custom_data, **bag_options)
        self.path = self.writer.path
        self._lock = threading.Lock()
        self._subs: dict[str, object] = {}
        self._types: dict[str, str] = {}
        self._stamp_offsets: dict[str, int | None] = {}
        self.closed = False
        for name, type_name in (topic_types or {}).items():
            self._subscribe(name, ros_types.normalize(type_name), offered=[])
        self._discover()
        self._timers = [
            node.create_timer(discovery_period, self._discover, callback_group=callback_group),
            node.create_timer(0.2, self.writer.maybe_flush, callback_group=callback_group),
        ]

    # --- selection and discovery ----------------------------------------------------------------
    def wants(self, topic: str) -> bool:
        if self._exclude and self._exclude.search(topic):
            return False
        if topic in self._explicit:
            return True
        if topic in HIDDEN_TOPICS:
            return False
        return self._all or bool(self._regex and self._regex.search(topic))

    @property
    def topics(self) -> dict[str, str]:
        """Topics subscribed so far: name -> type."""
        return dict(self._types)

    def _discover(self):
        if self.closed:
            return
        for name, types in self.node.get_topic_names_and_types():
            if name in self._subs or not types or not self.wants(name):
                continue
            if len(types) > 1:
                self.node.get_logger().warning(f"{name} has several types {types}; recording {types[0]}")
            offered = [p.qos_profile for p in self.node.get_publishers_info_by_topic(name)]
            try:
                self._subscribe(name, ros_types.normalize(types[0]), offered)
            except ros_types.UnknownTypeError as exc:
                self.node.get_logger().warning(f"not recording {name}: {exc}")
                self._subs[name] = None

    def _subscribe(self, name, type_name, offered):
        with self._lock:
            if name in self._subs:
                return
            cls = ros_types.message_class(type_name)
            self._types[name] = type_name
            self._stamp_offsets[name] = stamp_offset(type_name) if self.time_source == "header" else None

            def callback(data, info, topic=name):
                self._on_message(topic, data, info)

            self._subs[name] = self.node.create_subscription(
                cls, name, callback, ros_qos.subscription_qos(offered, self.queue_depth), raw=True,
                callback_group=self.callback_group,
            )

    def wait_for_publishers(self, topics, executor, timeout: float) -> bool:
        """Spin ``executor`` until each of ``topics`` has a matched publisher (True) or ``timeout`` passes."""
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            subs = [self._subs.get(t) for t in topics]
            if all(s is not None and s.get_publisher_count() > 0 for s in subs):
                return True
            executor.spin_once(timeout_sec=0.05)
        return False

    # --- writing ---------------------------------------------------------------------------------
    def _on_message(self, topic, data, info):
        if self.closed:
            return
        offset = self._stamp_offsets.get(topic)
        if offset is not None and len(data) >= offset + 8:
            log_time = cdr_stamp_ns(data, offset)
            if not self._note(topic, log_time, data):
                return
        else:
            log_time = self.node.get_clock().now().nanoseconds
        if topic not in self.writer.topics:
            offered = [ros_qos.to_dict(p.qos_profile) for p in self.node.get_publishers_info_by_topic(topic)]
            self.writer.add_topic(topic, self._types[topic], offered_qos_profiles=offered)
        publish_time = info.get("source_timestamp") if isinstance(info, dict) else None
        self.writer.write(topic, data, log_time, publish_time=publish_time or log_time)

    def _note(self, topic, stamp, data):
        """Book a message stamped ``stamp`` [ns]; False when it is a repeat to drop (``unique``)."""
        last = self.last_stamp.get(topic)
        if last is None or stamp > last:
            self.last_stamp[topic] = stamp
            self._at_last[topic] = {bytes(data)} if self.unique else set()
            return True
        if self.unique and stamp == last:
            seen = self._at_last[topic]
            if bytes(data) in seen:
                self.repeats += 1
                return False
            seen.add(bytes(data))
        return True

    def write(self, topic: str, msg, log_time: int, type_name: str | None = None):
        """Write a message straight into the bag (no DDS round trip): for what this process publishes itself.

        ``msg`` is a message instance (serialised by :mod:`twm_interface.cdr`: zero padding, so the bytes are the
        same every run) or its CDR bytes (then ``type_name`` is required).
        """
        if self.closed:
            return
        if isinstance(msg, (bytes, bytearray)):
            data = bytes(msg)
        else:
            type_name = type_name or ros_types.type_name_of(msg)
            data = cdr.serialize(type_name, cdr.values_of(msg))
        if topic not in self.writer.topics:
            self.writer.add_topic(topic, type_name)
        self.writer.write(topic, data, int(log_time))

    @property
    def message_count(self) -> int:
        return self.writer.message_count

    def close(self):
        """Stop subscribing and finish the bag (idempotent)."""
        with self._lock:
            if self.closed:
                return
            self.closed = True
            for timer in self._timers:
                self.node.destroy_timer(timer)
            for sub in self._subs.values():
                if sub is not None:
                    self.node.destroy_subscription(sub)
            self._subs.clear()
        self.writer.close()

    def summary(self) -> str:
        per_topic = ", ".join(f"{t.name} {t.message_count}" for t in self.writer.topics.values())
        return f"{self.message_count} messages on {len(self.writer.topics)} topics ({per_topic or 'none'})"


# --------------------------------------------------------------------------------------------------
# the node: twm_recorder / twm record
# --------------------------------------------------------------------------------------------------
def drain(executor, count, idle_spins: int = 5, max_time: float = 5.0):
    """Spin until ``count()`` stops growing for ``idle_spins`` spins (messages already received are taken)."""
    deadline = time.monotonic() + max_time
    idle, last = 0, count()
    while idle < idle_spins and time.monotonic() < deadline:
        executor.spin_once(timeout_sec=0.01)
        now = count()
        idle = idle + 1 if now == last else 0
        last = now


def add_arguments(parser: argparse.ArgumentParser):
    parser.add_argument("topics", nargs="*", help="topics to record (default: twm's: /twm/* and /diagnostics)")
    parser.add_argument("-o", "--output", help="bag directory to create (default: runs/record-<timestamp>)")
    parser.add_argument("-a", "--all", action="store_true", help="record every topic (except /rosout, /parameter_events)")
    parser.add_argument("-e", "--regex", help="record topics matching this regular expression")
    parser.add_argument("-x", "--exclude", help="do not record topics matching this regular expression")
    parser.add_argument("--use-sim-time", action="store_true", help="stamp messages with /clock time")
    parser.add_argument(
        "--time-source", choices=("receive", "header"), default="receive",
        help="log time of each message: when received (default, as rosbag2) or its header stamp",
    )
    parser.add_argument("-d", "--duration", type=float, default=0.0, help="stop after this many seconds (0: until Ctrl-C)")
    parser.add_argument("--chunk-interval", type=float, default=1.0, help="close a chunk after this many s (crash loss bound)")
    parser.add_argument("--chunk-size", type=int, default=1 << 20, help="close a chunk at this many bytes")
    parser.add_argument("--fsync", action="store_true", help="fsync after every chunk (survives power loss too)")
    parser.add_argument("--quiet", action="store_true", help="print only errors")


def default_output(prefix="record") -> str:
    return f"runs/{prefix}-{time.strftime('%Y%m%d-%H%M%S')}"


def run(args) -> int:
    """Record until SIGINT/SIGTERM/SIGHUP or ``--duration``; the bag is always finished."""
    from tqdm import tqdm

    output = args.output or default_output()
    with ros_session("twm_recorder", use_sim_time=args.use_sim_time, hangup=True) as ros:
        try:
            recorder = Recorder(
                ros.node, output, topics=args.topics, regex=args.regex, exclude=args.exclude, all_topics=args.all,
                time_source=args.time_source, chunk_interval=args.chunk_interval, chunk_size=args.chunk_size,
                fsync=args.fsync,
            )
        except (FileExistsError, ValueError, re.error) as exc:
            sys.stderr.write(f"twm record: {exc}\n")
            return 2
        if not args.quiet:
            print(f"Recording to {recorder.path} (Ctrl-C to stop)", flush=True)
        deadline = time.monotonic() + args.duration if args.duration > 0 else None
        shown = set()
        bar = tqdm(unit="msg", desc="recorded", file=sys.stderr, disable=args.quiet or not sys.stderr.isatty(),
                   leave=False)
        try:
            while not ros.stop.is_set() and (deadline is None or time.monotonic() < deadline):
                ros.executor.spin_once(timeout_sec=0.05)
                if not args.quiet and len(recorder.topics) != len(shown):
                    for name in sorted(set(recorder.topics) - shown):
                        tqdm.write(f"  subscribed {name} [{recorder.topics[name]}]", file=sys.stdout)
                        sys.stdout.flush()
                    shown = set(recorder.topics)
                if bar.n != recorder.message_count:
                    bar.update(recorder.message_count - bar.n)
            drain(ros.executor, lambda: recorder.message_count)  # what has arrived is recorded too
        finally:
            bar.close()
            recorder.close()
    if not args.quiet:
        print(f"Recorded {recorder.summary()} to {recorder.path}", flush=True)
    return 0


def main(argv=None):
    parser = argparse.ArgumentParser(prog="twm_recorder", description=__doc__.split("\n\n")[0])
    add_arguments(parser)
    args = parser.parse_args(remove_ros_args(sys.argv if argv is None else ["twm_recorder", *argv])[1:])
    return run(args)


if __name__ == "__main__":
    sys.exit(main())
