"""Damaged bags: every command that reads one exits non-zero naming the file and what is wrong, with no
traceback; `twm bag repair` keeps everything that is intact."""

import shutil

import pytest
from mcap.reader import make_reader
from mcap.records import Chunk, Message
from mcap.stream_reader import StreamReader, breakup_chunk
from test_bag_writer import write_bag
from twm_bag_compare import read_both
from twm_command import run_twm

from twm_tools.bag_reader import Bag

N = 400


@pytest.fixture(scope="module")
def whole(tmp_path_factory):
    """A sound bag of several chunks, and its chunk indexes."""
    path = tmp_path_factory.mktemp("bags") / "whole"
    write_bag(path, n=N, chunk_size=16 * 1024)
    with open(path / "whole_0.mcap", "rb") as fh:
        indexes = make_reader(fh).get_summary().chunk_indexes
    assert len(indexes) >= 4
    return path, indexes


def _flip(path, start, n=64):
    data = bytearray(path.read_bytes())
    data[start:start + n] = bytes(b ^ 0xFF for b in data[start:start + n])
    path.write_bytes(bytes(data))


def damage(kind, bag, indexes):
    """Damage ``bag`` in place as ``kind`` says."""
    mcap, meta = bag / "whole_0.mcap", bag / "metadata.yaml"
    middle = indexes[len(indexes) // 2]
    if kind == "binary metadata.yaml":
        meta.write_bytes(bytes(range(256)) * 4)
    elif kind == "metadata.yaml a YAML list":
        meta.write_text("- 1\n- 2\n")
    elif kind == "flipped bytes in a chunk":  # inside the compressed records, past the chunk's own header
        _flip(mcap, middle.chunk_start_offset + middle.chunk_length // 2)
    elif kind == "flipped bytes in a message index":  # no CRC of its own: the data section's CRC catches it
        _flip(mcap, min(middle.message_index_offsets.values()) + 8)


KINDS = ["binary metadata.yaml", "metadata.yaml a YAML list", "flipped bytes in a chunk",
         "flipped bytes in a message index"]


@pytest.mark.parametrize("kind", KINDS)
def test_every_command_refuses_a_damaged_bag_with_the_path_and_the_reason(whole, tmp_path, kind):
    bag = tmp_path / "whole"
    shutil.copytree(whole[0], bag)
    damage(kind, bag, whole[1])
    for args in (["bag", "info", bag], ["view", bag, "--no-viewer", "--force", "-o", tmp_path / "out.rrd"],
                 ["replay", bag, "--no-progress"]):
        r = run_twm(*args)
        assert r.returncode != 0, f"twm {args[0]} accepted a bag with {kind}"
        assert "Traceback" not in r.stderr, r.stderr
        line = r.stderr.strip().splitlines()[-1]
        assert str(bag) in line and ("metadata.yaml" in line if "metadata" in kind else "damaged" in line), line
        assert "Published" not in r.stdout  # nothing of a damaged bag reached the graph


def raw(bag):
    with Bag(bag) as b:
        return [(m.topic, m.log_time, m.data) for m in b.messages()]


def chunk_messages(mcap, index):
    """(topic, log time, data) of every message in the chunk that ``index`` describes."""
    with open(mcap, "rb") as fh:
        summary = make_reader(fh).get_summary()
        fh.seek(index.chunk_start_offset)
        chunk = next(r for r in StreamReader(fh, skip_magic=True, emit_chunks=True).records)
    assert isinstance(chunk, Chunk)
    return [(summary.channels[m.channel_id].topic, m.log_time, m.data)
            for m in breakup_chunk(chunk) if isinstance(m, Message)]


@pytest.mark.parametrize("kind", KINDS)
def test_repair_keeps_every_intact_message(whole, tmp_path, kind):
    bag = tmp_path / "whole"
    shutil.copytree(whole[0], bag)
    damage(kind, bag, whole[1])
    r = run_twm("bag", "repair", bag)
    assert "Traceback" not in r.stderr, r.stderr
    expected = raw(whole[0])
    if kind == "flipped bytes in a chunk":  # that chunk is lost and said to be; every other message is kept
        assert r.returncode == 1 and "could not be recovered" in r.stderr and "skipped damaged" in r.stdout, r
        lost = chunk_messages(whole[0] / "whole_0.mcap", whole[1][len(whole[1]) // 2])
        assert lost and all(m in expected for m in lost)
        expected = [m for m in expected if m not in lost]
    else:
        assert r.returncode == 0, r.stderr
    assert raw(bag) == expected
    assert len(read_both(bag)) == len(expected)  # and two independent readers agree on the repaired file
    assert run_twm("bag", "info", bag).returncode == 0
