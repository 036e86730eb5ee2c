"""Read the bags twm writes (and any rosbag2 MCAP bag): metadata, topics and raw or decoded messages."""

from __future__ import annotations

import dataclasses
import pathlib
from collections.abc import Iterator

import yaml
from mcap.reader import make_reader
from mcap.records import Message
from mcap.stream_reader import StreamReader

from twm_interface import ros_types
from twm_tools.bag_writer import METADATA_FILE, find_mcap, parse_qos


class BagError(RuntimeError):
    """A bag that cannot be read; the message says why and what to do."""


@dataclasses.dataclass
class Topic:
    name: str
    type: str
    message_count: int
    offered_qos_profiles: list
    type_hash: str = ""


@dataclasses.dataclass
class RawMessage:
    topic: str
    type: str
    log_time: int  # ns
    publish_time: int  # ns
    sequence: int
    data: bytes


def read_metadata(meta, bag) -> dict:
    """The ``rosbag2_bagfile_information`` of a metadata.yaml; BagError naming the file when it is not one."""
    try:
        data = yaml.safe_load(pathlib.Path(meta).read_text())
    except (UnicodeDecodeError, yaml.YAMLError) as exc:
        reason = f"not YAML text ({type(exc).__name__})"
    else:
        info = data.get("rosbag2_bagfile_information") if isinstance(data, dict) else None
        if isinstance(info, dict):
            return info
        reason = "no rosbag2_bagfile_information mapping"
    raise BagError(f"{meta}: not a rosbag2 metadata.yaml ({reason}); twm bag repair {bag} rewrites it from the MCAP "
                   "file")


class Bag:
    """A bag directory (or a bare ``.mcap`` file). Messages come in log-time order."""

    def __init__(self, path):
        self.path = pathlib.Path(path)
        if not self.path.exists():
            raise BagError(f"{self.path}: no such bag (a directory with metadata.yaml and an .mcap file)")
        try:
            self.mcap_path = find_mcap(self.path)
        except FileNotFoundError as exc:
            raise BagError(str(exc)) from None
        self.metadata = {}
        meta = (self.path if self.path.is_dir() else self.mcap_path.parent) / METADATA_FILE
        if meta.is_file():
            self.metadata = read_metadata(meta, self.path)
        self._fh = open(self.mcap_path, "rb")
        try:
            self._reader = make_reader(self._fh, validate_crcs=True)
            summary = self._reader.get_summary()
        except Exception as exc:  # any failure to read the summary means an unfinished or damaged file
            self._fh.close()
            raise BagError(
                f"{self.mcap_path} is not a finished MCAP file ({type(exc).__name__}: {exc}); if its recorder was "
                f"killed, repair it with: twm bag repair {self.path}"
            ) from None
        if summary is None:
            self._fh.close()
            raise BagError(f"{self.mcap_path} has no summary section; repair it with: twm bag repair {self.path}")
        self.summary = summary
        counts = summary.statistics.channel_message_counts if summary.statistics else {}
        self.topics: dict[str, Topic] = {}
        for cid, ch in summary.channels.items():
            schema = summary.schemas.get(ch.schema_id)
            self.topics[ch.topic] = Topic(
                name=ch.topic,
                type=schema.name if schema else "",
                message_count=counts.get(cid, 0),
                offered_qos_profiles=parse_qos(ch.metadata.get("offered_qos_profiles")),
                type_hash=ch.metadata.get("topic_type_hash", ""),
            )
        stats = summary.statistics
        self.start_ns = stats.message_start_time if stats else 0
        self.end_ns = stats.message_end_time if stats else 0
        self.message_count = stats.message_count if stats else 0

    @property
    def custom_data(self) -> dict:
        return dict(self.metadata.get("custom_data") or {})

    @property
    def duration_ns(self) -> int:
        return max(0, self.end_ns - self.start_ns)

    def messages(self, topics=None, start_ns=None, end_ns=None) -> Iterator[RawMessage]:
        """Raw messages in log-time order, optionally only ``topics`` and log times in [start_ns, end_ns).

        Each chunk is checked against its CRC as it is read; a damaged one raises BagError naming the file.
        """
        topics = list(topics) if topics is not None else None
        try:
            for schema, channel, message in self._reader.iter_messages(
                topics=topics, starting_at=start_ns, ending_before=end_ns, log_time_order=True
            ):
                yield RawMessage(
                    channel.topic, schema.name if schema else "", message.log_time, message.publish_time,
                    message.sequence, message.data,
                )
        except BagError:
            raise
        except Exception as exc:  # a CRC mismatch, a record or chunk that does not parse or decompress
            raise BagError(f"{self.mcap_path} is damaged ({type(exc).__name__}: {exc}); "
                           f"twm bag repair {self.path} keeps what is intact") from None

    def verify(self) -> list[str]:
        """What is wrong with the file (every record read in file order; each chunk's CRC and the data
        section's CRC checked, the messages counted against the summary); empty if it is sound."""
        count = 0
        try:
            with open(self.mcap_path, "rb") as fh:
                for record in StreamReader(fh, validate_crcs=True).records:
                    count += isinstance(record, Message)
        except Exception as exc:  # noqa: BLE001 - a CRC mismatch, a record that does not parse or decompress
            return [f"{self.mcap_path} is damaged ({type(exc).__name__}: {exc}); "
                    f"twm bag repair {self.path} keeps what is intact"]
        if count != self.message_count:
            return [f"{self.mcap_path}: {count} messages in the file, its summary counts {self.message_count}"]
        return []

    def decoded(self, topics=None, start_ns=None, end_ns=None):
        """(RawMessage, decoded message) pairs; decoding with the installed Python message classes."""
        from rclpy.serialization import deserialize_message

        classes = {}
        for raw in self.messages(topics, start_ns, end_ns):
            cls = classes.get(raw.type)
            if cls is None:
                cls = classes[raw.type] = ros_types.message_class(raw.type)
            yield raw, deserialize_message(raw.data, cls)

    def close(self):
        self._fh.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    def info(self) -> str:
        """A human summary like ``ros2 bag info``."""
        lines = [
            f"Bag:         {self.path}",
            f"File:        {self.mcap_path.name} ({self.mcap_path.stat().st_size / 1e6:.2f} MB)",
            f"Duration:    {self.duration_ns / 1e9:.3f} s",
            f"Start:       {self.start_ns / 1e9:.9f} s",
            f"Messages:    {self.message_count}",
            f"Chunks:      {len(self.summary.chunk_indexes)}",
        ]
        if self.custom_data:
            lines.append("Custom data: " + ", ".join(f"{k}={v}" for k, v in sorted(self.custom_data.items())))
        lines.append("Topics:")
        width = max((len(t.name) for t in self.topics.values()), default=0)
        for t in sorted(self.topics.values(), key=lambda t: t.name):
            lines.append(f"  {t.name:<{width}}  {t.type:<36} {t.message_count:>8} msgs")
        return "\n".join(lines)
