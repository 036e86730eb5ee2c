"""rosbag2-compatible bag writer (MCAP storage), crash-safe, and the repair of a bag cut short.

A bag is a directory holding ``metadata.yaml`` (rosbag2 format version 9) and one ``<dir>_0.mcap`` file:

* MCAP profile ``ros2``; each type's schema is encoded ``ros2msg``: the ``.msg`` text followed by every
  dependency's (rosbag2's LocalMessageDefinitionSource layout), so the file alone decodes every message;
* channels encoded ``cdr``, with the metadata rosbag2 writes: ``offered_qos_profiles`` (the v9 YAML list)
  and ``topic_type_hash`` (RIHS01);
* messages in zstd-compressed chunks, each followed by its message indexes; at close the summary section
  (schemas, channels, statistics, chunk and metadata indexes, summary offsets) and a ``rosbag2`` metadata
  record carrying ``serialized_metadata``, as rosbag2's MCAP storage plugin writes them.

Crash safety: a chunk is closed when it holds ``chunk_size`` bytes or has been open ``chunk_interval``
seconds, and then written straight to the operating system (no user-space buffer) together with its
indexes, and ``metadata.yaml`` is rewritten atomically to match. So a process killed with SIGKILL leaves a
file whose every completed chunk is intact, only the open chunk (at most ``chunk_interval`` s of data) is
lost, and ``metadata.yaml`` describes the completed chunks. ``repair(bag)`` then rebuilds the file from the
readable chunks (summary, indexes, footer) and rewrites ``metadata.yaml``. This module imports no rclpy.
"""

from __future__ import annotations

import dataclasses
import io
import mmap
import os
import pathlib
import threading
import time
from typing import Any

import yaml
from mcap.opcode import Opcode
from mcap.records import Channel, Chunk, Footer, Header, Message, Metadata, Schema, Statistics
from mcap.stream_reader import StreamReader, breakup_chunk

from twm_interface import ros_types
from twm_tools.mcap_file import McapFile

METADATA_FILE = "metadata.yaml"
ROSBAG2_VERSION = 9
ROS_DISTRO = "kilted"
LIBRARY = "twm_tools.bag_writer (mcap-python)"

# rmw's RMW_DURATION_INFINITE, as rosbag2 writes it in QoS profiles
INFINITE = {"sec": 9223372036, "nsec": 854775807}


def qos_profile(
    *,
    history: str = "keep_last",
    depth: int = 10,
    reliability: str = "reliable",
    durability: str = "volatile",
    deadline: dict | None = None,
    lifespan: dict | None = None,
    liveliness: str = "automatic",
    liveliness_lease_duration: dict | None = None,
    avoid_ros_namespace_conventions: bool = False,
) -> dict:
    """One offered QoS profile as rosbag2 v9 writes it (policy names lower case, durations sec/nsec)."""
    return {
        "history": history,
        "depth": int(depth),
        "reliability": reliability,
        "durability": durability,
        "deadline": dict(deadline or INFINITE),
        "lifespan": dict(lifespan or INFINITE),
        "liveliness": liveliness,
        "liveliness_lease_duration": dict(liveliness_lease_duration or INFINITE),
        "avoid_ros_namespace_conventions": bool(avoid_ros_namespace_conventions),
    }


def dump_qos(profiles: list[dict]) -> str:
    """The ``offered_qos_profiles`` channel-metadata string: the v9 YAML list."""
    return yaml.safe_dump(list(profiles), sort_keys=False, default_flow_style=False).strip() if profiles else ""


def parse_qos(text: str | list | None) -> list[dict]:
    if not text:
        return []
    return list(yaml.safe_load(text)) if isinstance(text, str) else list(text)


@dataclasses.dataclass
class TopicInfo:
    name: str
    type: str
    serialization_format: str = "cdr"
    offered_qos_profiles: list = dataclasses.field(default_factory=list)
    type_description_hash: str = ""
    channel_id: int = 0
    message_count: int = 0


class _Unbuffered(io.RawIOBase):
    """A write-only file whose every write goes straight to the OS (the mcap Writer buffers nothing then)."""

    def __init__(self, path: pathlib.Path):
        self._fd = os.open(path, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o644)
        self._pos = 0

    def writable(self):
        return True

    def write(self, data) -> int:
        view = memoryview(data).cast("B")
        while view:
            n = os.write(self._fd, view)
            view = view[n:]
            self._pos += n
        return len(data)

    def tell(self) -> int:
        return self._pos

    def flush(self):
        pass

    def fsync(self):
        os.fsync(self._fd)

    def close(self):
        if not self.closed:
            os.close(self._fd)
        super().close()


def _write_yaml_atomically(path: pathlib.Path, data: Any):
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_text(yaml.dump(data, Dumper=yaml.CSafeDumper, sort_keys=False, default_flow_style=False))
    os.replace(tmp, path)


def bag_metadata(
    *,
    file_name: str,
    topics: list[TopicInfo],
    start_ns: int,
    end_ns: int,
    compression: str,
    custom_data: dict | None,
    ros_distro: str = ROS_DISTRO,
) -> dict:
    """The ``rosbag2_bagfile_information`` mapping (version 9)."""
    count = sum(t.message_count for t in topics)
    if count == 0:
        start_ns = end_ns = 0
    duration = max(0, end_ns - start_ns)
    return {
        "version": ROSBAG2_VERSION,
        "storage_identifier": "mcap",
        "duration": {"nanoseconds": duration},
        "starting_time": {"nanoseconds_since_epoch": start_ns},
        "message_count": count,
        "topics_with_message_count": [
            {
                "topic_metadata": {
                    "name": t.name,
                    "type": t.type,
                    "serialization_format": t.serialization_format,
                    "offered_qos_profiles": list(t.offered_qos_profiles),
                    "type_description_hash": t.type_description_hash,
                },
                "message_count": t.message_count,
            }
            for t in topics
        ],
        # per-chunk compression inside the MCAP file ("storage" compression) is not rosbag2 file compression
        "compression_format": "",
        "compression_mode": "",
        "relative_file_paths": [file_name],
        "files": [
            {
                "path": file_name,
                "starting_time": {"nanoseconds_since_epoch": start_ns},
                "duration": {"nanoseconds": duration},
                "message_count": count,
            }
        ],
        "custom_data": dict(custom_data) if custom_data else None,
        "ros_distro": ros_distro,
    }




class BagWriter:
    """Write a rosbag2 bag directory; thread-safe. Use as a context manager or call ``close()``.

    ``path`` must not exist or be an empty directory. ``custom_data`` (str -> str) lands in metadata.yaml.
    """

    def __init__(
        self,
        path,
        *,
        chunk_size: int = 1 << 20,
        chunk_interval: float = 1.0,
        compression: str = "zstd",
        custom_data: dict | None = None,
        fsync: bool = False,
        clock=time.monotonic,
    ):
        self.path = pathlib.Path(path)
        if self.path.exists() and (not self.path.is_dir() or any(self.path.iterdir())):
            raise FileExistsError(f"bag directory {self.path} exists and is not empty")
        self.path.mkdir(parents=True, exist_ok=True)
        self.file_name = f"{self.path.name}_0.mcap"
        self.mcap_path = self.path / self.file_name
        self.metadata_path = self.path / METADATA_FILE
        self.chunk_size = int(chunk_size)
        self.chunk_interval = float(chunk_interval)
        self.compression = "" if compression in ("none", "") else compression
        self.custom_data = {str(k): str(v) for k, v in (custom_data or {}).items()}
        self._fsync = fsync
        self._clock = clock
        self._lock = threading.RLock()
        self._raw = _Unbuffered(self.mcap_path)
        self._writer = McapFile(self._raw, profile="ros2", library=LIBRARY, compression=self.compression)
        self._schemas: dict[str, int] = {}
        self.topics: dict[str, TopicInfo] = {}
        self._sequence: dict[str, int] = {}
        self._chunk_opened = None
        self._start_ns = None
        self._end_ns = 0
        self._flushed_counts: dict[str, int] = {}
        self._flushed_range = (0, 0)
        self.closed = False
        self.chunks_written = 0
        self._write_metadata_file(flushed=True)

    # --- topics and messages -------------------------------------------------------------------
    def add_topic(
        self,
        name: str,
        type_name: str,
        *,
        offered_qos_profiles: list[dict] | None = None,
        serialization_format: str = "cdr",
        type_hash: str | None = None,
        definition: str | None = None,
    ) -> TopicInfo:
        """Register a topic (once); its schema is registered with the first topic of its type."""
        with self._lock:
            self._check_open()
            if name in self.topics:
                return self.topics[name]
            type_name = ros_types.normalize(type_name)
            if type_name not in self._schemas:
                text = definition if definition is not None else ros_types.message_definition(type_name)
                self._schemas[type_name] = self._writer.add_schema(type_name, "ros2msg", text.encode())
            if type_hash is None:
                try:
                    type_hash = ros_types.type_hash(type_name)
                except ros_types.UnknownTypeError:
                    type_hash = ""
            profiles = list(offered_qos_profiles) if offered_qos_profiles is not None else [qos_profile()]
            channel_id = self._writer.add_channel(
                name, serialization_format, self._schemas[type_name],
                {"offered_qos_profiles": dump_qos(profiles), "topic_type_hash": type_hash},
            )
            info = TopicInfo(name, type_name, serialization_format, profiles, type_hash, channel_id)
            self.topics[name] = info
            self._sequence[name] = 0
            return info

    def write(self, topic: str, data: bytes, log_time: int, publish_time: int | None = None, sequence=None):
        """Append one serialized message to ``topic`` (registered with ``add_topic``); times in ns."""
        with self._lock:
            self._check_open()
            info = self.topics[topic]
            log_time = int(log_time)
            seq = self._sequence[topic] = self._sequence[topic] + 1
            self._writer.add_message(info.channel_id, log_time, data, log_time if publish_time is None else
                                     int(publish_time), (seq if sequence is None else int(sequence)) & 0xFFFFFFFF)
            info.message_count += 1
            if self._start_ns is None or log_time < self._start_ns:
                self._start_ns = log_time
            if log_time > self._end_ns:
                self._end_ns = log_time
            if self._chunk_opened is None:
                self._chunk_opened = self._clock()
            if self._writer.chunk_bytes >= self.chunk_size or self._clock() - self._chunk_opened >= self.chunk_interval:
                self._flush_locked()

    def maybe_flush(self):
        """Close the open chunk if it is older than ``chunk_interval`` (call periodically when idle)."""
        with self._lock:
            if not self.closed and self._chunk_opened is not None:
                if self._clock() - self._chunk_opened >= self.chunk_interval:
                    self._flush_locked()

    def flush(self):
        """Close the open chunk now: it and its indexes reach the OS, and metadata.yaml is updated."""
        with self._lock:
            if not self.closed:
                self._flush_locked()

    @property
    def message_count(self) -> int:
        return sum(t.message_count for t in self.topics.values())

    def close(self):
        """Write the last chunk, the rosbag2 metadata record, the summary and footer, and metadata.yaml."""
        with self._lock:
            if self.closed:
                return
            self._flush_locked()
            meta = self._metadata(flushed=False)
            self._writer.add_metadata("rosbag2", {"serialized_metadata": yaml.safe_dump(meta, sort_keys=False)})
            self._writer.finish()
            if self._fsync:
                self._raw.fsync()
            self._raw.close()
            self.closed = True
            _write_yaml_atomically(self.metadata_path, {"rosbag2_bagfile_information": meta})

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    # --- internals -----------------------------------------------------------------------------
    def _check_open(self):
        if self.closed:
            raise ValueError(f"bag {self.path} is closed")

    def _flush_locked(self):
        if self._chunk_opened is not None:
            self._writer.flush_chunk()  # the chunk and its message indexes, straight to the OS
            self.chunks_written += 1
            if self._fsync:
                self._raw.fsync()
            self._chunk_opened = None
        self._flushed_counts = {name: t.message_count for name, t in self.topics.items()}
        self._flushed_range = (self._start_ns or 0, self._end_ns)
        self._write_metadata_file(flushed=True)

    def _metadata(self, flushed: bool) -> dict:
        if flushed:
            topics = [dataclasses.replace(t, message_count=self._flushed_counts.get(n, 0)) for n, t in self.topics.items()]
            start, end = self._flushed_range
        else:
            topics = list(self.topics.values())
            start, end = self._start_ns or 0, self._end_ns
        return bag_metadata(
            file_name=self.file_name,
            topics=topics,
            start_ns=start,
            end_ns=end,
            compression=self.compression,
            custom_data=self.custom_data,
        )

    def _write_metadata_file(self, flushed: bool):
        _write_yaml_atomically(self.metadata_path, {"rosbag2_bagfile_information": self._metadata(flushed)})


# --------------------------------------------------------------------------------------------------
# reading what survived, and repair
# --------------------------------------------------------------------------------------------------
@dataclasses.dataclass
class Salvage:
    """What a tolerant scan of an MCAP file found."""

    header: Header | None = None
    schemas: dict = dataclasses.field(default_factory=dict)  # id -> Schema
    channels: dict = dataclasses.field(default_factory=dict)  # id -> Channel
    messages: list = dataclasses.field(default_factory=list)  # Message records, file order
    metadata: list = dataclasses.field(default_factory=list)  # Metadata records
    chunks: int = 0
    damaged: list = dataclasses.field(default_factory=list)  # the byte ranges skipped, and why
    counted: int | None = None  # messages the file's own summary counts, if it has a readable one
    complete: bool = False  # the file ends with a footer
    error: str | None = None  # why the scan stopped early, if it did


_MAGIC = b"\x89MCAP0\r\n"
_OPCODES = frozenset(int(op) for op in Opcode)


def _records_at(data, pos) -> tuple[list, int]:
    """The record framed at ``data[pos:]`` (a chunk broken up into its records, its CRC checked) and the
    offset after it. Raises ValueError if nothing valid is framed there, EOFError if the file ends inside it."""
    if pos + 9 > len(data):
        raise EOFError(f"cut short at byte {pos}")
    op, length = data[pos], int.from_bytes(data[pos + 1:pos + 9], "little")
    end = pos + 9 + length
    if op not in _OPCODES:
        raise ValueError(f"no record at byte {pos} (opcode 0x{op:02x})")
    if end > len(data):
        raise EOFError(f"cut short inside a record at byte {pos}")
    record = next(iter(StreamReader(io.BytesIO(data[pos:end]), skip_magic=True, emit_chunks=True).records))
    return (breakup_chunk(record, validate_crc=True) if isinstance(record, Chunk) else [record]), end


def _next_chunk(data, pos) -> int | None:
    """The offset of the next chunk after ``pos`` that frames, decompresses and passes its CRC."""
    while (pos := data.find(bytes([Opcode.CHUNK]), pos + 1)) != -1:
        try:
            _records_at(data, pos)
            return pos
        except Exception:  # noqa: BLE001 - not a chunk, only a byte that looks like its opcode
            continue
    return None


def salvage(mcap_path) -> Salvage:
    """Read every intact record of an MCAP file, in file order, up to where it is cut short.

    A chunk that fails its CRC or does not decompress, and a stretch of bytes that frames no record (a
    damaged length, say), are skipped and named in ``damaged``; the scan goes on at the next intact chunk.
    """
    out = Salvage()
    with open(mcap_path, "rb") as fh, mmap.mmap(fh.fileno(), 0, access=mmap.ACCESS_READ) as data:
        if data[:len(_MAGIC)] != _MAGIC:
            out.error = "no MCAP magic at the start"
            return out
        pos = len(_MAGIC)
        while pos < len(data) and not out.complete:
            try:
                records, end = _records_at(data, pos)
            except Exception as exc:  # noqa: BLE001 - damaged or cut short: resume at the next intact chunk
                resume = _next_chunk(data, pos)
                if resume is None and isinstance(exc, EOFError):  # the file ends inside this record
                    out.error = str(exc)
                    break
                out.damaged.append(f"bytes {pos}-{resume or len(data)}: {type(exc).__name__}: {exc}")
                if resume is None:
                    break
                pos = resume
                continue
            out.chunks += data[pos] == Opcode.CHUNK
            for rec in records:
                if isinstance(rec, Header):
                    out.header = rec
                elif isinstance(rec, Schema):
                    out.schemas[rec.id] = rec
                elif isinstance(rec, Channel):
                    out.channels[rec.id] = rec
                elif isinstance(rec, Message):
                    out.messages.append(rec)
                elif isinstance(rec, Metadata):
                    out.metadata.append(rec)
                elif isinstance(rec, Statistics):
                    out.counted = rec.message_count
                elif isinstance(rec, Footer):
                    out.complete = True
            pos = end
    return out


@dataclasses.dataclass
class RepairReport:
    bag: pathlib.Path
    mcap: pathlib.Path
    messages: int
    chunks_read: int
    was_complete: bool
    stopped_because: str | None
    backup: pathlib.Path | None
    damaged: list = dataclasses.field(default_factory=list)  # byte ranges skipped, and why
    counted: int | None = None  # messages the file's own summary counted (None: it had no readable one)

    @property
    def lost(self) -> int | None:
        """Messages missing from the repaired file: 0, a count, or None when damage hid how many."""
        if self.counted is not None:
            return max(0, self.counted - self.messages)
        return None if self.damaged else 0

    def __str__(self):
        state = "was complete (re-indexed)" if self.was_complete else f"was cut short ({self.stopped_because})"
        if self.damaged:
            lost = "an unknown number of" if self.lost is None else str(self.lost)
            state += f", damaged: {lost} messages lost"
        lines = [
            f"{self.mcap}: {state}",
            f"  recovered {self.messages} messages from {self.chunks_read} complete chunks",
            *(f"  skipped damaged {d}" for d in self.damaged),
            f"  rewrote {self.mcap.name} (summary, indexes, footer) and {METADATA_FILE}",
        ]
        if self.backup:
            lines.append(f"  the original file is kept as {self.backup}")
        return "\n".join(lines)


def find_mcap(bag) -> pathlib.Path:
    """The MCAP file of a bag directory (from metadata.yaml when readable), or ``bag`` if it is a file."""
    bag = pathlib.Path(bag)
    if not bag.exists():
        raise FileNotFoundError(f"{bag}: no such bag (a directory with metadata.yaml and an .mcap file)")
    if bag.is_file():
        return bag
    meta = bag / METADATA_FILE
    if meta.is_file():
        try:
            info = yaml.safe_load(meta.read_text())["rosbag2_bagfile_information"]
            for rel in info.get("relative_file_paths") or []:
                if (bag / rel).is_file():
                    return bag / rel
        except Exception:  # noqa: BLE001 - a damaged metadata.yaml is what repair is for
            pass
    found = sorted(bag.glob("*.mcap"))
    if not found:
        raise FileNotFoundError(f"no .mcap file in {bag}")
    return found[0]


def repair(bag, *, backup: bool = True, compression: str = "zstd") -> RepairReport:
    """Rebuild a bag's MCAP file from its readable chunks and rewrite its metadata.yaml.

    Works on a bag cut short (killed recorder: no summary, no footer, maybe a half-written chunk) and on a
    complete one (then it just re-indexes). The original file is kept as ``<name>.orig`` unless
    ``backup=False``. Message data, times, sequence numbers, schemas, channel metadata and the custom data
    of metadata.yaml are preserved; the rosbag2 metadata record is regenerated.
    """
    bag = pathlib.Path(bag)
    mcap_path = find_mcap(bag)
    bag_dir = mcap_path.parent if bag.is_file() else bag
    found = salvage(mcap_path)
    if found.header is None:
        raise ValueError(f"{mcap_path}: not an MCAP file or nothing readable ({found.error})")
    custom = {}
    old_meta = bag_dir / METADATA_FILE
    if old_meta.is_file():
        try:
            custom = yaml.safe_load(old_meta.read_text())["rosbag2_bagfile_information"].get("custom_data") or {}
        except Exception:  # noqa: BLE001
            custom = {}
    tmp = mcap_path.with_name(mcap_path.name + ".repairing")
    if tmp.exists():
        tmp.unlink()
    out = open(tmp, "wb")
    writer = McapFile(out, profile=found.header.profile or "ros2", library=found.header.library or LIBRARY,
                      compression=compression)
    schema_ids, channel_ids, topics = {}, {}, {}
    for sid, schema in sorted(found.schemas.items()):
        schema_ids[sid] = writer.add_schema(schema.name, schema.encoding, schema.data)
    for cid, ch in sorted(found.channels.items()):
        channel_ids[cid] = writer.add_channel(ch.topic, ch.message_encoding, schema_ids.get(ch.schema_id, 0), ch.metadata)
        schema = found.schemas.get(ch.schema_id)
        topics[cid] = TopicInfo(
            name=ch.topic,
            type=schema.name if schema else "",
            serialization_format=ch.message_encoding,
            offered_qos_profiles=parse_qos(ch.metadata.get("offered_qos_profiles")),
            type_description_hash=ch.metadata.get("topic_type_hash", ""),
            channel_id=channel_ids[cid],
        )
    start, end = None, 0
    for m in found.messages:
        if m.channel_id not in channel_ids:
            continue
        writer.add_message(channel_ids[m.channel_id], m.log_time, m.data, m.publish_time, m.sequence)
        if writer.chunk_bytes >= 1 << 20:
            writer.flush_chunk()
        topics[m.channel_id].message_count += 1
        start = m.log_time if start is None else min(start, m.log_time)
        end = max(end, m.log_time)
    meta = bag_metadata(
        file_name=mcap_path.name,
        topics=list(topics.values()),
        start_ns=start or 0,
        end_ns=end,
        compression=compression,
        custom_data=custom,
    )
    for rec in found.metadata:
        if rec.name != "rosbag2":
            writer.add_metadata(rec.name, rec.metadata)
    writer.add_metadata("rosbag2", {"serialized_metadata": yaml.safe_dump(meta, sort_keys=False)})
    writer.finish()
    out.close()
    backup_path = None
    if backup:
        backup_path = mcap_path.with_name(mcap_path.name + ".orig")
        os.replace(mcap_path, backup_path)
    os.replace(tmp, mcap_path)
    _write_yaml_atomically(bag_dir / METADATA_FILE, {"rosbag2_bagfile_information": meta})
    return RepairReport(
        bag=bag_dir,
        mcap=mcap_path,
        messages=sum(t.message_count for t in topics.values()),
        chunks_read=found.chunks,
        was_complete=found.complete,
        stopped_because=found.error,
        backup=backup_path,
        damaged=found.damaged,
        counted=found.counted,
    )
