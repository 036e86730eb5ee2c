"""Replay: publish a bag's topics into a running graph.

Two ways to pace it:

* **recorded timing** (default): each message goes out when its log time comes, relative to the first one
  replayed, scaled by ``rate`` (2.0: twice as fast); ``start_offset`` skips the first seconds; ``loop``
  starts over at the end. With ``clock`` the replayer also publishes ``/clock`` with the bag's time (at
  ``clock_rate`` Hz and just before each message), so nodes with ``use_sim_time`` follow the bag.
* **following /clock** (``follow_clock``): for headless stepping runs, where the model owns the clock. On
  each ``/clock`` tick t the replayer publishes every message due at t: those whose time (the header stamp
  when the type has one, else the log time) is <= t, in order. Replayed into a fresh model (DriveCommand)
  or driver + model (DriverCommand), this is the lockstep upstream of docs/DESIGN.md and reproduces the
  recorded run bit for bit.

Topic selection (``topics``) and remapping (``remap``: recorded name -> published name). Messages are
published as the recorded CDR bytes, with the QoS profile the recorded publishers offered.
"""

from __future__ import annotations

import argparse
import bisect
import sys
import threading
import time

from rclpy.node import Node
from rclpy.qos import QoSProfile
from rclpy.utilities import remove_ros_args
from rosgraph_msgs.msg import Clock

from twm_interface import ros_types
from twm_tools import ros_qos
from twm_tools.bag_reader import Bag, BagError
from twm_tools.recorder import cdr_stamp_ns, stamp_offset
from twm_tools.ros_session import ros_session


def parse_remap(items) -> dict[str, str]:
    """``["/a:=/b", ...]`` -> ``{"/a": "/b"}``."""
    out = {}
    for item in items or []:
        if ":=" not in item:
            raise ValueError(f"remapping {item!r} is not of the form OLD:=NEW")
        old, new = item.split(":=", 1)
        if not old or not new:
            raise ValueError(f"remapping {item!r} is not of the form OLD:=NEW")
        out[old] = new
    return out


def _time_msg(ns: int):
    clock = Clock()
    clock.clock.sec, clock.clock.nanosec = divmod(int(ns), 1_000_000_000)
    return clock


class Replayer:
    """Replay ``bag`` (a path or an open ``Bag``) through publishers on ``node``."""

    def __init__(
        self,
        node: Node,
        bag,
        *,
        topics=None,
        remap: dict | None = None,
        rate: float = 1.0,
        start_offset: float = 0.0,
        loop: bool = False,
        clock: bool = False,
        clock_rate: float = 100.0,
        follow_clock: bool = False,
        callback_group=None,
    ):
        if rate <= 0:
            raise ValueError("rate must be > 0")
        if follow_clock and (loop or clock):
            raise ValueError("follow_clock takes the time from /clock: loop and clock do not apply")
        self.error = None  # why the replay stopped early (a damaged chunk), if it did
        self.node = node
        self.bag = bag if isinstance(bag, Bag) else Bag(bag)
        self.remap = dict(remap or {})
        unknown = set(topics or []) - set(self.bag.topics)
        if unknown:
            raise ValueError(f"not in the bag: {', '.join(sorted(unknown))} (it has {', '.join(sorted(self.bag.topics))})")
        self.topics = [t for t in (topics or self.bag.topics) if t != "/clock" or not (clock or follow_clock)]
        self.rate = float(rate)
        self.start_ns = self.bag.start_ns + int(round(start_offset * 1e9))
        self.loop = loop
        self.clock_rate = clock_rate
        self.follow_clock = follow_clock
        self.published = 0
        self.done = threading.Event()
        self._stop = threading.Event()
        self.publishers = {}
        for topic in self.topics:
            info = self.bag.topics[topic]
            cls = ros_types.message_class(info.type)
            qos = ros_qos.publisher_qos(info.offered_qos_profiles)
            self.publishers[topic] = node.create_publisher(cls, self.remap.get(topic, topic), qos)
        self.clock_pub = node.create_publisher(Clock, "/clock", QoSProfile(depth=10)) if clock else None
        self._thread = None
        self._pending = []
        self._keys = []
        self._next = 0
        if follow_clock:
            self._load_for_clock()
            self._clock_sub = node.create_subscription(
                Clock, "/clock", self._on_clock, QoSProfile(depth=100), callback_group=callback_group
            )

    # --- common -------------------------------------------------------------------------------
    def wait_for_subscribers(self, executor, timeout: float, topics=None) -> bool:
        """Spin until every publisher (or those of ``topics``) has a subscriber; False on timeout."""
        pubs = [self.publishers[t] for t in (topics or self.publishers)]
        deadline = time.monotonic() + timeout
        while not all(p.get_subscription_count() > 0 for p in pubs):
            if time.monotonic() > deadline:
                return False
            executor.spin_once(timeout_sec=0.05)
        return True

    def _publish(self, raw):
        self.publishers[raw.topic].publish(raw.data)
        self.published += 1

    def stop(self):
        self._stop.set()
        if self._thread is not None:
            self._thread.join(timeout=5)

    def close(self, ack_timeout: float = 5.0):
        """Stop, wait until reliable subscribers acknowledged what was sent (so nothing is lost on exit), clean up."""
        from rclpy.duration import Duration

        self.stop()
        for pub in self.publishers.values():
            try:
                pub.wait_for_all_acked(Duration(seconds=ack_timeout))
            except Exception:  # noqa: BLE001 - best effort: a best-effort publisher has nothing to wait for
                pass
        for pub in self.publishers.values():
            self.node.destroy_publisher(pub)
        if self.clock_pub is not None:
            self.node.destroy_publisher(self.clock_pub)
        if self.follow_clock:
            self.node.destroy_subscription(self._clock_sub)
        self.bag.close()

    @property
    def progress_ns(self) -> int:
        """Bag time replayed so far, from the first message replayed."""
        return getattr(self, "_progress_ns", 0)

    @property
    def total_ns(self) -> int:
        return max(0, self.bag.end_ns - self.start_ns)

    # --- recorded timing ----------------------------------------------------------------------
    def start(self):
        """Start publishing in a background thread (recorded timing); ``done`` is set at the end."""
        if self.follow_clock:
            raise RuntimeError("a follow_clock replayer publishes from /clock callbacks; do not start() it")
        self._thread = threading.Thread(target=self._run, name="twm-replay", daemon=True)
        self._thread.start()
        return self

    def _sleep_until(self, wall: float) -> bool:
        """Sleep until monotonic time ``wall``; False if stopped meanwhile."""
        while True:
            delay = wall - time.monotonic()
            if delay <= 0:
                return not self._stop.is_set()
            if self._stop.wait(min(delay, 0.1)):
                return False

    def _run(self):
        try:
            while not self._stop.is_set():
                self._run_once()
                if not self.loop:
                    break
        except BagError as exc:  # a chunk that fails its CRC or does not parse: stop, and say so
            self.error = str(exc)
        finally:
            self.done.set()

    def _run_once(self):
        wall0 = time.monotonic()
        clock_period = 1.0 / self.clock_rate if self.clock_pub is not None and self.clock_rate > 0 else None
        next_clock = wall0

        def bag_time(wall):
            return self.start_ns + int((wall - wall0) * self.rate * 1e9)

        for raw in self.bag.messages(self.topics, start_ns=self.start_ns):
            due = wall0 + (raw.log_time - self.start_ns) / 1e9 / self.rate
            while clock_period is not None and next_clock < due:  # clock ticks before this message
                if not self._sleep_until(next_clock):
                    return
                self.clock_pub.publish(_time_msg(bag_time(next_clock)))
                next_clock += clock_period
            if not self._sleep_until(due):
                return
            if self.clock_pub is not None:
                self.clock_pub.publish(_time_msg(raw.log_time))
            self._publish(raw)
            self._progress_ns = raw.log_time - self.start_ns

    # --- following /clock ---------------------------------------------------------------------
    def _load_for_clock(self):
        offsets = {t: stamp_offset(self.bag.topics[t].type) for t in self.topics}
        items = []
        for raw in self.bag.messages(self.topics, start_ns=self.start_ns):
            off = offsets[raw.topic]
            key = cdr_stamp_ns(raw.data, off) if off is not None and len(raw.data) >= off + 8 else raw.log_time
            items.append((key, raw.log_time, len(items), raw))
        items.sort(key=lambda x: x[:3])
        self._pending = [x[3] for x in items]
        self._keys = [x[0] for x in items]
        self._first_key = self._keys[0] if self._keys else 0
        if not items:
            self.done.set()

    def _on_clock(self, msg):
        t = msg.clock.sec * 1_000_000_000 + msg.clock.nanosec
        self.publish_due(t)

    def publish_due(self, t_ns: int) -> int:
        """Publish every message due at time ``t_ns`` not yet published (follow_clock); returns how many."""
        end = bisect.bisect_right(self._keys, t_ns)
        n = 0
        while self._next < end:
            self._publish(self._pending[self._next])
            self._next += 1
            n += 1
        if self._keys:
            self._progress_ns = max(0, min(t_ns, self._keys[-1]) - self._first_key)
        if self._next >= len(self._pending):
            self.done.set()
        return n


# --------------------------------------------------------------------------------------------------
# the node: twm_replay / twm replay
# --------------------------------------------------------------------------------------------------
def add_arguments(parser: argparse.ArgumentParser):
    parser.add_argument("bag", help="bag directory (metadata.yaml + .mcap) or .mcap file")
    parser.add_argument("-r", "--rate", type=float, default=1.0, help="replay speed factor (2: twice as fast)")
    parser.add_argument("-s", "--start-offset", type=float, default=0.0, help="skip this many seconds of the bag")
    parser.add_argument("-t", "--topics", nargs="+", help="replay only these topics")
    parser.add_argument("-m", "--remap", nargs="+", metavar="OLD:=NEW", help="publish recorded topic OLD as NEW")
    parser.add_argument("-l", "--loop", action="store_true", help="start over at the end")
    parser.add_argument(
        "--clock", nargs="?", type=float, const=100.0, default=None, metavar="HZ",
        help="publish /clock from the bag's time (default 100 Hz) for nodes with use_sim_time",
    )
    parser.add_argument(
        "--follow-clock", action="store_true",
        help="headless lockstep: publish the messages stamped <= t on each /clock tick t of a stepping model",
    )
    parser.add_argument(
        "--wait-for-subscribers", type=float, default=0.0, metavar="SEC",
        help="wait up to SEC seconds for every replayed topic to have a subscriber before starting",
    )
    parser.add_argument(
        "--resimulate", action="store_true",
        help="start fresh model and driver nodes (headless stepping, start parameters from the bag) and replay the "
             "recorded DriverCommands and scenario changes into them in lockstep; records the new run under runs/",
    )
    parser.add_argument("--drive-commands", action="store_true",
                        help="with --resimulate: replay /twm/drive_command into a fresh model alone (no driver)")
    parser.add_argument("-o", "--output", help="with --resimulate: run directory of the new run")
    parser.add_argument("--no-progress", action="store_true", help="no progress bar")


def resimulate(args) -> int:
    from twm_tools.scenario_runner import Resimulation, RunError

    try:
        run = Resimulation(args.bag, drive_commands=args.drive_commands, run_dir=args.output,
                           progress=not args.no_progress)
    except (BagError, RunError, ValueError) as exc:
        sys.stderr.write(f"twm replay: {exc}\n")
        return 2
    print(f"Resimulating {args.bag} ({run.command_topic} into fresh "
          f"{'driver and model' if run.needs_driver else 'model'}) into {run.run_dir}", flush=True)
    try:
        result = run.run()
    except RunError as exc:
        sys.stderr.write(f"twm replay: {exc}\n")
        return 1
    print(f"Ran {result.sim_duration:.2f} s in {result.wall_time:.1f} s; the new bag is {result.bag}")
    return 0


def run(args) -> int:

    from tqdm import tqdm

    if args.resimulate:
        return resimulate(args)
    try:
        remap = parse_remap(args.remap)
        bag = Bag(args.bag)
    except (ValueError, BagError) as exc:
        sys.stderr.write(f"twm replay: {exc}\n")
        return 2
    with ros_session("twm_replay") as ros:
        problems = bag.verify()  # a damaged bag is refused before anything is published
        if problems:
            sys.stderr.write(f"twm replay: {problems[0]}\n")
            return 1
        try:
            replayer = Replayer(
                ros.node, bag, topics=args.topics, remap=remap, rate=args.rate, start_offset=args.start_offset,
                loop=args.loop, clock=args.clock is not None, clock_rate=args.clock or 100.0,
                follow_clock=args.follow_clock,
            )
        except ValueError as exc:
            sys.stderr.write(f"twm replay: {exc}\n")
            return 2
        if args.wait_for_subscribers > 0 and not replayer.wait_for_subscribers(ros.executor, args.wait_for_subscribers):
            sys.stderr.write(f"twm replay: not every topic had a subscriber within {args.wait_for_subscribers} s; going on\n")
        names = ", ".join(replayer.remap.get(t, t) for t in replayer.topics)
        print(f"Replaying {bag.path} ({bag.duration_ns / 1e9:.2f} s) on {names}", flush=True)
        if not args.follow_clock:
            replayer.start()
        bar = tqdm(total=round(replayer.total_ns / 1e9, 2), unit="s", disable=args.no_progress, file=sys.stderr,
                   bar_format="{l_bar}{bar}| {n:.2f}/{total:.2f} s bag time [{elapsed}<{remaining}]")
        while not ros.stop.is_set() and not replayer.done.is_set():
            ros.executor.spin_once(timeout_sec=0.05)
            bar.n = round(replayer.progress_ns / 1e9, 2)
            bar.refresh()
        bar.n = bar.total if replayer.done.is_set() else bar.n
        bar.close()
        replayer.close()
        print(f"Published {replayer.published} messages", flush=True)
        if replayer.error:
            sys.stderr.write(f"twm replay: {replayer.error}\n")
            return 1
    return 0


def main(argv=None):
    parser = argparse.ArgumentParser(prog="twm_replay", description=__doc__.split("\n\n")[0])
    add_arguments(parser)
    args = parser.parse_args(remove_ros_args(sys.argv if argv is None else ["twm_replay", *argv])[1:])
    return run(args)


if __name__ == "__main__":
    sys.exit(main())
