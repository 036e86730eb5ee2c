"""The in-process engine against the real nodes: every shipped scenario gives the same states, bit for bit.

Each scenario runs twice, headless: on the graph (twm_model and twm_driver processes over FastDDS, this
process their lockstep upstream: ``twm run --graph``) and in the engine (``twm run``). Topic by topic the two
bags hold the same schemas and, at the same log times, the same messages: the same serialised bytes (or the
same bytes but for the tail past the message's end that rclpy's size estimate leaves), else, decoded, the same
values (floats compared exactly) and stamps. The graph's bag is read back whole by two independent readers
(rosbags and mcap-ros2-support), which agree message by message. Messages of one topic sharing a log time
(the model's and the driver's diagnostics) are compared as a set: which of two publishers the recorder hears
first at one instant is not part of the run."""

import os
import signal
import threading
import time

import pytest
from twm_bag_compare import plain, read_both, read_raw, same_cdr

from twm_tools import scenario
from twm_tools.bag_writer import find_mcap
from twm_tools.engine import Engine
from twm_tools.scenario_runner import ScenarioRunner

pytestmark = [pytest.mark.ros, pytest.mark.timeout(1800)]


def _decoded(schema, text, data):
    """A message's CDR bytes decoded by rosbags from its schema, as plain data."""
    from rosbags.typesys import Stores, get_types_from_msg, get_typestore

    store = _STORES.get(schema)
    if store is None:
        store = _STORES[schema] = get_typestore(Stores.EMPTY)
        store.register(get_types_from_msg(text.decode(), schema))
    return plain(store.deserialize_cdr(data, schema))


_STORES = {}


def _differing(a, b, path=""):
    """The paths (and values) where two plain messages differ, for the failure's text."""
    if isinstance(a, dict) and isinstance(b, dict):
        return [d for k in sorted(a.keys() | b.keys()) for d in _differing(a.get(k), b.get(k), f"{path}.{k}")]
    if isinstance(a, list) and isinstance(b, list) and len(a) == len(b):
        return [d for i, (x, y) in enumerate(zip(a, b, strict=True)) for d in _differing(x, y, f"{path}[{i}]")]
    return [] if a == b else [f"{path}: {a!r} != {b!r}"]


def _assert_same_states(name, graph, engine):
    """The graph's and the engine's bags hold the same topics, schemas and messages at the same log times."""
    read_both(graph.bag)  # the two independent readers agree on the graph's recording
    a, b = read_raw(find_mcap(graph.bag)), read_raw(find_mcap(engine.bag))
    assert sorted(a) == sorted(b)
    for topic, (schema, text, records) in a.items():
        assert (schema, text) == b[topic][:2], topic
        others = b[topic][2]
        assert len(records) == len(others), topic
        for i, ((t, x), (u, y)) in enumerate(zip(records, others, strict=True)):
            assert t == u, f"{name} {topic} message {i}: log time {t} (graph) against {u} (engine)"
            if not same_cdr(x, y):
                g, e = _decoded(schema, text, x), _decoded(schema, text, y)
                assert g == e, f"{name} {topic} message {i} at {t} ns, graph != engine in: {_differing(g, e)}"
    return a


@pytest.mark.parametrize("name", scenario.packaged())
def test_engine_and_graph_record_the_same_states(name, tmp_path):
    s = scenario.load(name)
    graph = ScenarioRunner(s, mode="stepping", run_dir=tmp_path / "graph").run()
    engine = Engine(s, run_dir=tmp_path / "engine").run()
    a = _assert_same_states(name, graph, engine)
    ticks = round(s.duration * 100) + 1
    assert len(a["/twm/motor_state"][2]) == len(a["/twm/driver_status"][2]) == ticks  # every tick, once, to the end


def test_a_driver_paused_until_the_model_publishes_a_step_again_changes_nothing(tmp_path):
    """Only the wire shows it: a driver that stalls (a loaded machine) makes the waiting model publish the
    step's outputs again, and the driver, resumed, answers each copy. The copies are repeats, not new inputs:
    the recording, the nodes' input counts in their diagnostics among it, is the engine's."""
    s = scenario.load("example")
    runner = ScenarioRunner(s, mode="stepping", run_dir=tmp_path / "graph")
    paused = {}

    def pause():  # at 1 s of motor time stop the driver until the recorder has heard the model publish again
        try:
            while getattr(runner, "sim_time", 0.0) < 1.0:
                time.sleep(0.005)
            driver = next(p for p in runner.graph.procs if p.name == "driver")
            before = runner.recorder.repeats
            os.kill(driver.proc.pid, signal.SIGSTOP)
            try:
                deadline = time.monotonic() + 60.0
                while runner.recorder.repeats < before + 2 and time.monotonic() < deadline:
                    time.sleep(0.005)
            finally:
                os.kill(driver.proc.pid, signal.SIGCONT)
            paused.update(at=runner.sim_time, repeats=runner.recorder.repeats - before)
        except Exception as exc:  # noqa: BLE001 - reported by the test below
            paused["error"] = repr(exc)

    thread = threading.Thread(target=pause, daemon=True)
    thread.start()
    graph = runner.run()
    thread.join(10.0)
    assert "error" not in paused and paused["repeats"] >= 2, paused  # the model did publish the step again
    _assert_same_states("example, driver paused", graph, Engine(s, run_dir=tmp_path / "engine").run())
