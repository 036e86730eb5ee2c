"""The same scenario run twice gives a bag with the same message bytes, topic by topic, message by message.

Both ways of running a scenario: the in-process engine (``twm run``) and the graph (``twm run --graph``:
twm_model and twm_driver processes over FastDDS, recorded from the wire). The MCAP files are read raw (no
decoding): the CDR bytes of every message and its log time must be equal (the messages of one topic sharing a
log time as a set). On the graph the nodes publish zero-padded CDR wherever a message holds strings (rclpy's
serialisation leaves padding uninitialised, so two equal diagnostics could differ in their bytes).
"""

import collections

import pytest
from mcap.reader import make_reader

from twm_tools import scenario
from twm_tools.bag_writer import find_mcap
from twm_tools.engine import Engine
from twm_tools.scenario_runner import ScenarioRunner

pytestmark = [pytest.mark.ros, pytest.mark.timeout(900)]


def _messages(bag):
    """{topic: [(log time ns, CDR bytes)]} of a bag's MCAP file, in file order."""
    out = collections.defaultdict(list)
    with open(find_mcap(bag), "rb") as fh:
        for _, channel, message in make_reader(fh).iter_messages(log_time_order=False):
            out[channel.topic].append((message.log_time, message.data))
    return out


def _assert_identical(a, b):
    assert sorted(a) == sorted(b)
    for topic, records in a.items():
        assert len(records) == len(b[topic]), topic
        assert [t for t, _ in records] == [t for t, _ in b[topic]], f"{topic}: log times differ"
        # messages sharing a log time compared as a set: which of two publishers (the model's and the driver's
        # diagnostics at one instant) the recorder hears first is not part of the run
        ours, theirs = sorted(records), sorted(b[topic])
        differ = [i for i, (x, y) in enumerate(zip(ours, theirs, strict=True)) if x != y]
        assert not differ, f"{topic}: {len(differ)} of {len(records)} messages differ, the first at index {differ[0]}"


def test_engine_runs_of_one_scenario_record_the_same_bytes(tmp_path):
    s = scenario.load("example")
    first, second = (_messages(Engine(s, run_dir=tmp_path / name).run().bag) for name in ("a", "b"))
    _assert_identical(first, second)


def test_graph_runs_of_one_scenario_record_the_same_bytes(tmp_path):
    s = scenario.load("example")
    first, second = (_messages(ScenarioRunner(s, mode="stepping", run_dir=tmp_path / name).run().bag)
                     for name in ("a", "b"))
    _assert_identical(first, second)
