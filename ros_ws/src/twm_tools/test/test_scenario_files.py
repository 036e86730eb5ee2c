"""Scenario files: the shipped ones load and say what they should; the parser compiles steps into a timeline
and rejects mistakes with a message naming the file, step and field."""

import pytest
import yaml

from twm_tools import scenario
from twm_tools.scenario import ScenarioError, parse
from twm_tools.scenario_runner import ScenarioRunner

SHIPPED = {"demo", "fig3_41_cooled", "fig3_41_uncooled", "speed_load_step", "fault_drill"}


def doc(**overrides):
    base = {"schema": "twm-scenario/1", "name": "t", "steps": [{"enable": True, "speed": 5.0}, {"wait": 2.0}]}
    base.update(overrides)
    return base


def test_shipped_scenarios_are_packaged_and_valid():
    assert SHIPPED <= set(scenario.packaged())
    for name in scenario.packaged():
        s = scenario.load(name)
        assert s.name == name, f"{name}.yaml names itself {s.name!r}"
        assert s.duration > 0 and s.events and s.description


def test_figure_3_41_pair_differs_only_in_cooling():
    cooled, uncooled = scenario.load("fig3_41_cooled"), scenario.load("fig3_41_uncooled")
    assert cooled.model["cooling"] == "forced_air" and uncooled.model["cooling"] == "natural"
    assert cooled.model["rotor"] == uncooled.model["rotor"] == "0.115"  # the thesis's 0.115" lip rotor
    valve = [e for e in uncooled.events if e.kind == "model_params"]
    assert [(e.t, e.args) for e in valve] == [(300.0, {"cooling": "forced_air"})]  # valve opened at five minutes
    assert cooled.duration == uncooled.duration >= 600.0


def test_demo_has_start_up_speed_steps_a_load_step_and_a_warm_up():
    s = scenario.load("demo")
    assert s.model["preset"] == "usr60" and s.driver["preset"] == "usr60"
    commands = [e for e in s.events if e.kind == "command"]
    assert commands[0].t == 0.0 and commands[0].args["enable"] is True
    assert commands[0].args["tracking_mode"] == 0  # amplitude hold, as the Shinsei driver
    speeds = [e.args["speed_setpoint"] for e in commands if "speed_setpoint" in e.args]
    assert len(set(speeds)) >= 3  # start-up speed and two steps
    loads = [e for e in s.events if e.kind == "load"]
    assert any(e.args["constant_torque"] > 0 for e in loads) and any(e.args["constant_torque"] == 0 for e in loads)
    assert s.duration <= 60.0  # make demo stays short


def test_fault_drill_injects_and_clears_every_fault():
    s = scenario.load("fault_drill")
    faults = [e.args for e in s.events if e.kind == "fault"]
    injected = {f["name"] for f in faults if f["active"]}
    cleared = {f["name"] for f in faults if not f["active"]}
    assert injected == cleared == set(scenario.FAULTS)


def test_steps_compile_to_a_timeline():
    s = parse(doc(steps=[
        {"enable": True, "speed": -5.0, "tracking": "phase_lock"},
        {"wait": 1.5},
        {"load": {"constant_torque": 0.2, "use_topic": True}, "ambient": 30, "wait": 0.5},
        {"at": 4.0, "fault": {"inject": "supply_sag", "magnitude": 0.25}, "cooling": "forced_air"},
        {"fault": {"clear": "supply_sag"}, "reset": True, "note": "done", "wait": 1.0},
    ]))
    assert s.duration == 5.0
    got = [(e.t, e.kind, e.args) for e in s.events]
    assert got == [
        (0.0, "command", {"enable": True, "speed_setpoint": 5.0, "direction": -1, "tracking_mode": 1}),
        (1.5, "load", {"constant_torque": 0.2, "use_topic": True}),
        (1.5, "model_params", {"ambient_temperature": 30.0}),
        (4.0, "model_params", {"cooling": "forced_air"}),
        (4.0, "fault", {"name": "supply_sag", "active": True, "magnitude": 0.25}),
        (4.0, "fault", {"name": "supply_sag", "active": False, "magnitude": 0.0}),
        (4.0, "reset", {"keep_position": False}),
        (4.0, "note", {"text": "done"}),
    ]
    assert [e.t for e in s.events_between(1.5, 4.0)] == [4.0] * 5


def test_explicit_duration_extends_the_run():
    assert parse(doc(duration=10.0)).duration == 10.0


@pytest.mark.parametrize(
    ("data", "message"),
    [
        (doc(schema="twm-scenario/0"), "schema = 'twm-scenario/0': one of twm-scenario/1"),
        (doc(name="two words"), "name = 'two words': must be a non-empty word"),
        (doc(steps=[{"enable": True, "sped": 3}]), "step 0/sped: unknown (did you mean 'speed'?)"),
        (doc(steps=[{"enable": "yes"}]), "step 0/enable = 'yes': must be true or false"),
        (doc(steps=[{"wait": 2}, {"at": 1.0}]), "step 1/at = 1: before the current scenario time 2 s"),
        (doc(steps=[{"tracking": "amplitude"}]), "step 0/tracking = 'amplitude': one of amplitude_hold, phase_lock"),
        (doc(steps=[{"load": {"viscous": -1.0}}]), "step 0/load.viscous = -1: outside [0, 100] N m s/rad"),
        (doc(steps=[{"load": {"torque": 1.0}}]), "step 0/load.torque: unknown"),
        (doc(steps=[{"fault": {"inject": "meltdown"}}]), "step 0/fault.inject = 'meltdown': one of sensor_disconnected"),
        (doc(steps=[{"fault": {"inject": "supply_sag", "magnitude": 2}}]),
         "step 0/fault.magnitude (supply_sag: fraction of nominal lost) = 2: outside [0, 1]"),
        (doc(steps=[{"cooling": "water"}]), "step 0/cooling = 'water': one of natural, forced_air"),
        (doc(steps=[{"enable": True}]), "duration: the scenario lasts 0 s"),
        (doc(duration=1.0, steps=[{"enable": True}, {"at": 2.0, "speed": 1.0}]),
         "step 1/at 2 s: after the end of the scenario (1 s)"),
        (doc(model={"mode": "realtime"}), "model.mode: is set by the runner"),
        (doc(speed=3), "my.yaml: speed: unknown"),
        (doc(steps=[{"speed": 3, "direction": 1, "wait": 1}, {"speed": -3, "direction": 1}]), "contradicts"),
    ],
)
def test_mistakes_are_reported_with_where_they_are(data, message):
    with pytest.raises(ScenarioError) as exc:
        parse(data, "my.yaml")
    assert message in str(exc.value)
    assert str(exc.value).startswith("my.yaml")


def test_load_by_path_and_unknown_name(tmp_path):
    path = tmp_path / "mine.yaml"
    path.write_text(yaml.safe_dump(doc(name="mine")))
    assert scenario.load(path).name == "mine"
    with pytest.raises(ScenarioError, match="no scenario named 'nope'; shipped: demo"):
        scenario.load("nope")
    (tmp_path / "bad.yaml").write_text("steps: [unclosed")
    with pytest.raises(ScenarioError, match="not valid YAML"):
        scenario.load(tmp_path / "bad.yaml")


def test_changes_due_at_zero_become_start_parameters():
    s = parse(doc(model={"preset": "usr60", "ambient_temperature": 25.0}, driver={"encoder": True}, steps=[
        {"enable": True, "speed": 7.0, "load": {"constant_torque": 0.1}, "cooling": "forced_air",
         "driver_params": {"command_timeout": 1.0}, "fault": {"inject": "sensor_noisy", "magnitude": 0.5}},
        {"at": 1.0, "load": {"viscous": 0.01}},
    ]))
    runner = ScenarioRunner(s, mode="stepping")
    model, driver = runner.node_parameters()
    command, faults, load = runner.schedule.command, runner.schedule.first(), runner._load
    assert model["mode"] == "stepping" and model["step_sync"] is True
    assert model["ambient_temperature"] == 25.0 and model["cooling"] == "forced_air"
    assert model["load_constant_torque"] == 0.1
    assert driver == {"preset": "usr60", "encoder": True, "command_timeout": 1.0, "use_sim_time": True,
                      "command_sync": True, "command_sync_timeout": 120.0}
    assert model["step_sync_timeout"] == 120.0
    assert command["enable"] is True and command["speed_setpoint"] == 7.0
    assert [f.args["name"] for f in faults] == ["sensor_noisy"]
    assert load["constant_torque"] == 0.1 and load["viscous"] == 0.0  # the later load step keeps the torque
    rt_model, rt_driver = ScenarioRunner(s, mode="realtime").node_parameters()
    assert rt_model["mode"] == "realtime" and rt_driver["use_sim_time"] is False
