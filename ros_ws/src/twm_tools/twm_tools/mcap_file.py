"""A lean MCAP writer (format version 0, https://mcap.dev/spec) for the bags twm writes.

It writes what ``mcap.writer.Writer`` writes with ``IndexType.ALL``, chunking, statistics, summary offsets,
repeated schemas and channels and CRCs — magic, header; schemas, channels and messages in chunks, each
followed by its message indexes; metadata records; data end; the summary (schemas, channels, statistics,
chunk and metadata indexes), the summary offsets and the footer — at a fraction of the cost per message:
a message is one ``struct`` call appended to the open chunk (~1 µs against ~6 µs through ``mcap.writer``),
which is what lets the in-process engine record a run at tens of times real time. Reading stays with the
``mcap`` package (and any other MCAP reader: the tests read these files with ``mcap`` and ``rosbags``).

The caller decides when a chunk ends (:meth:`McapFile.flush_chunk`); every record goes straight to the
file object given, which should not buffer (a chunk on disk is then complete the moment it is written).
"""

from __future__ import annotations

import struct
import zlib

MAGIC = b"\x89MCAP0\r\n"
(HEADER, FOOTER, SCHEMA, CHANNEL, MESSAGE, CHUNK, MESSAGE_INDEX, CHUNK_INDEX, _, _, STATISTICS, METADATA,
 METADATA_INDEX, SUMMARY_OFFSET, DATA_END) = range(1, 16)

_MESSAGE = struct.Struct("<BQHIQQ")  # opcode, length, channel id, sequence, log time, publish time
_U16, _U32, _U64 = struct.Struct("<H"), struct.Struct("<I"), struct.Struct("<Q")


def _record(opcode, content: bytes) -> bytes:
    return struct.pack("<BQ", opcode, len(content)) + content


def _str(text: str) -> bytes:
    data = text.encode()
    return _U32.pack(len(data)) + data


def _str_map(mapping: dict) -> bytes:
    body = b"".join(_str(k) + _str(v) for k, v in mapping.items())
    return _U32.pack(len(body)) + body


def _compressor(compression: str):
    if compression == "zstd":
        import zstandard

        return zstandard.ZstdCompressor().compress
    if compression == "lz4":
        import lz4.frame

        return lz4.frame.compress
    if compression == "":
        return None
    raise ValueError(f"unknown MCAP chunk compression {compression!r} (zstd, lz4 or none)")


class McapFile:
    """Writes one MCAP file to ``stream`` (anything with ``write(bytes)``; the writer counts the offsets).

    Use :meth:`add_schema`, :meth:`add_channel`, :meth:`add_message`, :meth:`flush_chunk` (close the open
    chunk), :meth:`add_metadata` and, once, :meth:`finish` (the last chunk, the summary and the footer).
    """

    def __init__(self, stream, *, profile="ros2", library="", compression="zstd"):
        self._stream = stream
        self._offset = 0
        self._crc = 0
        self.compression = "" if compression in ("", "none") else compression
        self._compress = _compressor(self.compression)
        self.schemas: dict[int, bytes] = {}  # id -> record
        self.channels: dict[int, bytes] = {}
        self.message_count = 0
        self.channel_counts: dict[int, int] = {}
        self.start_time = self.end_time = 0
        self._chunk_indexes: list[bytes] = []
        self._metadata_indexes: list[bytes] = []
        self.metadata_count = 0
        self._reset_chunk()
        self._write(MAGIC + _record(HEADER, _str(profile) + _str(library)))

    # ---- records ----------------------------------------------------------------------------------------
    def add_schema(self, name: str, encoding: str, data: bytes) -> int:
        sid = len(self.schemas) + 1
        record = _record(SCHEMA, _U16.pack(sid) + _str(name) + _str(encoding) + _U32.pack(len(data)) + bytes(data))
        self.schemas[sid] = record
        self._chunk += record
        return sid

    def add_channel(self, topic: str, message_encoding: str, schema_id: int, metadata: dict) -> int:
        cid = len(self.channels) + 1
        record = _record(CHANNEL, _U16.pack(cid) + _U16.pack(schema_id) + _str(topic) + _str(message_encoding)
                         + _str_map(metadata))
        self.channels[cid] = record
        self.channel_counts[cid] = 0
        self._chunk += record
        return cid

    def add_message(self, channel_id: int, log_time: int, data: bytes, publish_time: int, sequence: int):
        """Append one message to the open chunk (times in ns, ``sequence`` a uint32)."""
        chunk = self._chunk
        self._index.setdefault(channel_id, []).append((log_time, len(chunk)))
        chunk += _MESSAGE.pack(MESSAGE, 22 + len(data), channel_id, sequence, log_time, publish_time)
        chunk += data
        if self._chunk_messages == 0:
            self._chunk_start = self._chunk_end = log_time
        elif log_time < self._chunk_start:
            self._chunk_start = log_time
        elif log_time > self._chunk_end:
            self._chunk_end = log_time
        self._chunk_messages += 1
        self.channel_counts[channel_id] += 1

    @property
    def chunk_bytes(self) -> int:
        """Bytes in the open chunk (uncompressed)."""
        return len(self._chunk)

    def flush_chunk(self):
        """Write the open chunk and its message indexes (nothing when it holds no message)."""
        if self._chunk_messages == 0:
            return
        data = bytes(self._chunk)
        body = data if self._compress is None else self._compress(data)
        chunk = _record(CHUNK, struct.pack("<QQQI", self._chunk_start, self._chunk_end, len(data), zlib.crc32(data))
                        + _str(self.compression) + _U64.pack(len(body)) + body)
        start = self._offset
        indexes, offsets = bytearray(), {}
        for cid, entries in self._index.items():
            offsets[cid] = start + len(chunk) + len(indexes)
            pairs = b"".join(_U64.pack(t) + _U64.pack(o) for t, o in entries)
            indexes += _record(MESSAGE_INDEX, _U16.pack(cid) + _U32.pack(len(pairs)) + pairs)
        self._write(chunk + indexes)
        offset_map = b"".join(_U16.pack(c) + _U64.pack(o) for c, o in offsets.items())
        self._chunk_indexes.append(_record(CHUNK_INDEX, struct.pack(
            "<QQQQ", self._chunk_start, self._chunk_end, start, len(chunk)) + _U32.pack(len(offset_map))
            + offset_map + _U64.pack(len(indexes)) + _str(self.compression) + _U64.pack(len(body)) + _U64.pack(len(data))))
        if self.message_count == 0:
            self.start_time, self.end_time = self._chunk_start, self._chunk_end
        else:
            self.start_time = min(self.start_time, self._chunk_start)
            self.end_time = max(self.end_time, self._chunk_end)
        self.message_count += self._chunk_messages
        self._reset_chunk()

    def add_metadata(self, name: str, metadata: dict):
        """A metadata record (after the open chunk, which is flushed first)."""
        self.flush_chunk()
        record = _record(METADATA, _str(name) + _str_map(metadata))
        self._metadata_indexes.append(_record(METADATA_INDEX, _U64.pack(self._offset) + _U64.pack(len(record))
                                              + _str(name)))
        self._write(record)
        self.metadata_count += 1

    def finish(self):
        """The last chunk, data end, the summary, the summary offsets and the footer."""
        self.flush_chunk()
        self._write(_record(DATA_END, _U32.pack(self._crc)))
        summary_start = self._offset
        self._crc = 0
        groups = []
        counts = b"".join(_U16.pack(c) + _U64.pack(n) for c, n in self.channel_counts.items())
        statistics = _record(STATISTICS, struct.pack(
            "<QHIIIIQQ", self.message_count, len(self.schemas), len(self.channels), 0, self.metadata_count,
            len(self._chunk_indexes), self.start_time, self.end_time) + _U32.pack(len(counts)) + counts)
        for opcode, records in ((SCHEMA, list(self.schemas.values())), (CHANNEL, list(self.channels.values())),
                                (STATISTICS, [statistics]), (CHUNK_INDEX, self._chunk_indexes),
                                (METADATA_INDEX, self._metadata_indexes)):
            if records:
                data = b"".join(records)
                groups.append(_record(SUMMARY_OFFSET, struct.pack("<BQQ", opcode, self._offset, len(data))))
                self._write(data)
        offsets_start = self._offset
        self._write(b"".join(groups))
        footer = struct.pack("<BQQQ", FOOTER, 20, summary_start, offsets_start)
        self._write(footer)
        self._stream.write(_U32.pack(self._crc) + MAGIC)
        self._offset += 12

    # ---- internals --------------------------------------------------------------------------------------
    def _reset_chunk(self):
        self._chunk = bytearray()
        self._index: dict[int, list] = {}
        self._chunk_messages = 0
        self._chunk_start = self._chunk_end = 0

    def _write(self, data: bytes):
        self._stream.write(data)
        self._offset += len(data)
        self._crc = zlib.crc32(data, self._crc)
