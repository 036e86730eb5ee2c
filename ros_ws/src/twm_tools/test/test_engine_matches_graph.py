"""The in-process engine against the real nodes: every shipped scenario gives the same states, bit for bit.

Each scenario runs twice, headless: on the graph (twm_model and twm_driver processes over FastDDS, this
process their lockstep upstream: ``twm run --graph``) and in the engine (``twm run``). Both bags are read
back by two independent readers (rosbags and mcap-ros2-support) and compared topic by topic: the same
messages with the same values (floats compared exactly), the same stamps. Messages of one topic sharing a
stamp (the model's and the driver's diagnostics) are compared as a set: which of two publishers the recorder
hears first at one instant is not part of the run.
"""

import pytest
from twm_bag_compare import read_both

from twm_tools import scenario
from twm_tools.engine import Engine
from twm_tools.scenario_runner import ScenarioRunner

pytestmark = [pytest.mark.ros, pytest.mark.timeout(1800)]


def _by_topic(records):
    """{topic: sorted [(stamp, repr of the message)]}."""
    out = {}
    for topic, _, stamp, msg in records:
        out.setdefault(topic, []).append((stamp, repr(msg)))
    return {t: sorted(v) for t, v in out.items()}


@pytest.mark.parametrize("name", scenario.packaged())
def test_engine_and_graph_record_the_same_states(name, tmp_path):
    s = scenario.load(name)
    graph = ScenarioRunner(s, mode="stepping", run_dir=tmp_path / "graph").run()
    engine = Engine(s, run_dir=tmp_path / "engine").run()
    a, b = _by_topic(read_both(graph.bag)), _by_topic(read_both(engine.bag))
    assert sorted(a) == sorted(b)
    for topic in a:
        assert len(a[topic]) == len(b[topic]), topic
        for i, (x, y) in enumerate(zip(a[topic], b[topic], strict=True)):
            assert x == y, f"{name} {topic} message {i}:\n graph:  {x}\n engine: {y}"
    ticks = round(s.duration * 100) + 1
    assert len(a["/twm/motor_state"]) == len(a["/twm/driver_status"]) == ticks  # every tick, once, to the end
