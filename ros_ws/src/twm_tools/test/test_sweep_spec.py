"""The sweep file: expansion into runs (grid, list, random with a seed, set), override addressing, content
addressed run ids, and validation errors that name the file, the field and the reason."""

import copy
import pathlib

import pytest
import yaml
from hypothesis import given, settings
from hypothesis import strategies as st

from twm_tools import cli
from twm_tools.sweep import spec
from twm_tools.sweep.spec import SweepError

ROOT = pathlib.Path(__file__).resolve().parents[4]
BASE = {
    "schema": "twm-scenario/1", "name": "base", "duration": 4.0,
    "model": {"preset": "usr60", "ambient_temperature": 22.0}, "driver": {"preset": "usr60"},
    "steps": [{"enable": True, "speed": 10.0}, {"at": 2.0, "load": {"constant_torque": 0.1}}, {"at": 3.0, "speed": 5.0}],
}


def sweep(**fields):
    return {"schema": "twm-sweep/1", "name": "t", "scenario": copy.deepcopy(BASE), "plot": False, **fields}


def parse(**fields):
    return spec.parse(sweep(**fields), "s.yaml")


def test_grid_list_and_random_multiply_and_set_applies_to_every_run():
    s = parse(set={"model.cooling": "forced_air"},
              grid={"driver.tracking.amplitude_gain_hz_per_s": [1000, 3000], "steps[1].load.constant_torque": [0.1, 0.2]},
              list=[{"ambient": 10}, {"ambient": 30, "load.inertia": 1e-4}],
              random={"samples": 3, "seed": 7, "axes": {"steps[2].speed": {"uniform": [4.0, 8.0]}}})
    assert len(s.runs) == 2 * 2 * 2 * 3
    assert s.axes == ["driver.tracking.amplitude_gain_hz_per_s", "steps[1].load.constant_torque", "ambient",
                      "load.inertia", "steps[2].speed"]
    assert s.sampled == {"steps[2].speed"}
    first = s.runs[0]
    assert first.model == {"cooling": "forced_air", "ambient_temperature": 10.0}
    assert first.driver == {"tracking.amplitude_gain_hz_per_s": 1000.0}  # an integer made the setting's float
    assert [r.overrides["driver.tracking.amplitude_gain_hz_per_s"] for r in s.runs[::12]] == [1000.0, 3000.0]  # first slowest
    assert s.runs[3].model["load_inertia"] == 1e-4 and "load_inertia" not in first.model
    assert len({r.id for r in s.runs}) == len(s.runs)
    assert [r.index for r in s.runs] == list(range(len(s.runs)))


def test_step_overrides_change_the_compiled_timeline():
    s = parse(grid={"steps[1].load.constant_torque": [0.3], "steps[1].at": [2.5], "steps[2].speed": [-6.0],
                    "steps[0].driver_params.tracking.amplitude_gain_hz_per_s": [500.0]})
    events = {(e.step, e.kind): e for e in s.runs[0].scenario.events}
    assert events[1, "load"].t == 2.5 and events[1, "load"].args == {"constant_torque": 0.3}
    assert events[2, "command"].args == {"speed_setpoint": 6.0, "direction": -1}
    assert events[0, "driver_params"].args == {"tracking.amplitude_gain_hz_per_s": 500.0}  # a key the step lacked


def test_shortcuts_set_both_nodes_and_start_parameters_override_the_scenario():
    run = parse(list=[{"preset": "usr60", "rotor": "0.115", "load.constant_torque": 0.2, "ambient": 35.0}]).runs[0]
    assert run.model == {"preset": "usr60", "rotor": "0.115", "load_constant_torque": 0.2, "ambient_temperature": 35.0}
    assert run.driver == {"preset": "usr60", "rotor": "0.115"}


def test_random_samples_follow_the_seed_and_stay_in_their_ranges():
    axes = {"ambient": {"uniform": [10.0, 40.0]}, "driver.tracking.amplitude_gain_hz_per_s": {"log_uniform": [300, 3e4]},
            "driver.noise_seed": {"integers": [1, 3]}, "model.cooling": {"choice": ["natural", "forced_air"]}}
    a = parse(random={"samples": 12, "seed": 3, "axes": axes})
    b = parse(random={"samples": 12, "seed": 3, "axes": axes})
    c = parse(random={"samples": 12, "seed": 4, "axes": axes})
    assert [r.id for r in a.runs] == [r.id for r in b.runs] != [r.id for r in c.runs]
    for r in a.runs:
        o = r.overrides
        assert 10.0 <= o["ambient"] <= 40.0 and 300 <= o["driver.tracking.amplitude_gain_hz_per_s"] <= 3e4
        assert o["driver.noise_seed"] in (1, 2, 3) and o["model.cooling"] in ("natural", "forced_air")
    assert {r.overrides["driver.noise_seed"] for r in a.runs} == {1, 2, 3}


def test_run_ids_address_content_only():
    ids = [r.id for r in parse(grid={"ambient": [10.0, 20.0]}).runs]
    renamed = sweep(grid={"ambient": [10.0, 20.0]}, name="other", description="words")
    renamed["scenario"].update(name="renamed", description="other words")
    assert [r.id for r in spec.parse(renamed, "elsewhere.yaml").runs] == ids
    assert [r.id for r in parse(grid={"model.ambient_temperature": [10, 20]}).runs] == ids  # same parameter
    assert [r.id for r in parse(grid={"ambient": [10.0, 20.5]}).runs][0] == ids[0]
    assert [r.id for r in parse(grid={"ambient": [10.0, 20.5]}).runs][1] != ids[1]
    assert parse(grid={"ambient": [10.0, 20.0]}, metrics={"band": 0.05}).runs[0].id != ids[0]  # metrics differ


@settings(max_examples=20, deadline=None)
@given(st.lists(st.floats(-20.0, 80.0, allow_nan=False), min_size=1, max_size=4, unique=True))
def test_a_grid_and_a_list_of_the_same_values_are_the_same_runs(values):
    grid = parse(grid={"ambient": values}).runs
    listed = parse(list=[{"ambient": v} for v in values]).runs
    assert [r.id for r in grid] == [r.id for r in listed]
    assert [r.model["ambient_temperature"] for r in grid] == values


def test_files_shipped_scenarios_and_relative_paths(tmp_path):
    (tmp_path / "scenarios").mkdir()
    (tmp_path / "scenarios" / "base.yaml").write_text(yaml.safe_dump(BASE))
    (tmp_path / "a.yaml").write_text(yaml.safe_dump({**sweep(grid={"ambient": [10.0, 20.0]}),
                                                     "scenario": "scenarios/base.yaml"}))
    from_file = spec.load(tmp_path / "a.yaml")
    assert [r.id for r in from_file.runs] == [r.id for r in parse(grid={"ambient": [10.0, 20.0]}).runs]
    shipped = spec.parse({**sweep(grid={"ambient": [10.0]}), "scenario": "example"}, "s.yaml")
    assert shipped.runs[0].scenario.name == "example" and shipped.runs[0].metrics.window == (0.0, 6.0)


BAD = [
    ({"schema": "twm-sweep/2"}, "s.yaml.schema: must be 'twm-sweep/1'"),
    ({"gird": {}}, "s.yaml: unknown key 'gird' (did you mean 'grid'?)"),
    ({"scenario": "no_such"}, "s.yaml.scenario: no shipped scenario 'no_such'"),
    ({"grid": {"drivr.encoder": [True]}}, "s.yaml.grid[drivr.encoder][0]: unknown override 'drivr.encoder' "
                                          "(did you mean 'driver.encoder'?)"),
    ({"grid": {"driver.tracking.amplitude_gain": [1.0]}},
     "unknown driver parameter 'tracking.amplitude_gain' (did you mean 'tracking.amplitude_gain_hz_per_s'?)"),
    ({"grid": {"model.ambient": [1.0]}}, "unknown model parameter 'ambient'"),
    ({"grid": {"model.duration": [1.0]}}, "unknown model parameter 'duration'"),
    ({"grid": {"load.torque": [1.0]}}, "s.yaml.grid[load.torque][0]: unknown load field 'torque'"),
    ({"grid": {"ambient": []}}, "s.yaml.grid[ambient]: must be a non-empty list of values"),
    ({"grid": {"ambient": [1.0, 2.0, 1.0]}}, "s.yaml.grid[ambient][2]: 1.0 is listed twice"),
    ({"grid": {"ambient": ["warm"]}}, "s.yaml.grid[ambient][0]: must be a finite number, got 'warm'"),
    ({"grid": {"ambient": [float("nan")]}}, "s.yaml.grid[ambient][0]: must be a finite number, got nan"),
    ({"grid": {"driver.encoder": [1]}}, "s.yaml.grid[driver.encoder][0]: must be true or false, got 1"),
    ({"grid": {"driver.feedback_timeout": [-1.0]}}, "twm_driver.feedback_timeout = -1: outside [0, 3600] s"),
    ({"grid": {"driver.frequency.start_hz": [50000.0]}},
     "s.yaml.grid[driver.frequency.start_hz][0]: driver (with the changes at t = 0): frequency.start_hz = 50000: "
     "must be in the band"),
    ({"grid": {"model.load_viscous": [-1.0]}},
     "s.yaml.grid[model.load_viscous][0]: model.load_viscous = -1: outside [0, 100] N m s/rad"),
    ({"list": [{"ambient": [1, 2]}]}, "s.yaml.list[0][ambient]: an override value must be a boolean, number or string"),
    ({"grid": {"steps[3].speed": [1.0]}}, "s.yaml.grid[steps[3].speed][0]: the scenario has 3 steps"),
    ({"grid": {"steps[1].load.torque": [1.0]}}, "s.yaml.grid[steps[1].load.torque][0]: s.yaml.scenario: step 1/load.torque: "
                                                "unknown"),
    ({"grid": {"steps[2].at": [1.0]}}, "s.yaml.scenario: step 2/at = 1: before the current scenario time 2 s"),
    ({"grid": {"ambient": [1.0, 2.0]}, "set": {"model.ambient_temperature": 3.0}},
     "s.yaml: model.ambient_temperature and ambient set the same thing"),
    ({"grid": {"ambient": [1.0, 2.0]}, "list": [{"ambient": 3.0}]}, "s.yaml: ambient is given in two places"),
    ({"grid": {"steps[1].load.constant_torque": [0.2]}, "list": [{"steps[1].load.viscous": 0.0}],
      "set": {"model.cooling": "natural"}}, None),  # two fields of one step: fine
    ({"list": [{"driver.noise_seed": 1}, {"driver.noise_seed": "x"}]}, "must be an integer, got 'x'"),
    ({"list": [{"preset": "usr61"}]},
     "s.yaml.list[0][preset]: model (with the changes at t = 0): twm_model.preset = 'usr61': one of"),
    ({"list": [{"rotor": "0.2"}]}, "s.yaml.list[0][rotor]: model (with the changes at t = 0): usr60: unknown rotor '0.2'"),
    ({"list": [{"ambient": 1.0}, {"ambient": 1}]}, "s.yaml: runs 0 and 1 are the same run (ambient=1.0)"),
    ({"random": {"samples": 2, "axes": {"ambient": {"uniform": [1.0, 2.0]}}}}, "s.yaml.random.seed: is required"),
    ({"random": {"samples": 2, "seed": 1, "axes": {"ambient": {"uniform": [2.0, 1.0]}}}},
     "s.yaml.random.axes[ambient].uniform: low must be below high"),
    ({"random": {"samples": 2, "seed": 1, "axes": {"ambient": {"normal": [2.0, 1.0]}}}},
     "s.yaml.random.axes[ambient]: unknown key 'normal'"),
    ({"random": {"samples": 2, "seed": 1, "axes": {"ambient": {"log_uniform": [0.0, 1.0]}}}}, "must be > 0.0"),
    ({"metrics": {"window": [1.0, 9.0]}}, "s.yaml: run 0 (the base scenario): the metrics window ends at 9 s, after "
                                          "the scenario (4 s)"),
    ({"metrics": {"window": [3.0, 2.0]}}, "s.yaml.metrics.window: t0 must be before t1"),
    ({"metrics": {"window": [3.0, 4.0], "steady": 2.0}}, "metrics.steady (2 s) is longer than the window (1 s)"),
    ({"metrics": {"band": 0.0}}, "s.yaml.metrics.band: must be > 0.0, got 0.0"),
]


@pytest.mark.parametrize("fields, message", BAD)
def test_mistakes_name_the_file_the_field_and_the_reason(fields, message):
    if message is None:
        parse(**fields)
        return
    with pytest.raises(SweepError) as exc:
        parse(**fields)
    assert message in str(exc.value)


def test_a_mistake_in_the_base_scenario_is_reported_in_its_terms():
    doc = sweep()
    doc["scenario"]["steps"][0]["speed"] = "fast"
    with pytest.raises(SweepError, match=r"s.yaml.scenario: step 0/speed = 'fast': must be a number"):
        spec.parse(doc, "s.yaml")


def test_plot_defaults_to_the_axes_that_vary_and_refuses_an_unplotted_one():
    grid = {"ambient": [10.0, 20.0], "steps[1].load.constant_torque": [0.1, 0.2], "model.cooling": ["natural"]}
    p = spec.parse({**sweep(grid=grid), "plot": {}}, "s.yaml").plot
    assert p == {"metrics": list(spec.DEFAULT_PLOT), "x": "ambient", "y": "steps[1].load.constant_torque",
                 "facet": None}
    chosen = {"metrics": ["overshoot_pct"], "x": "steps[1].load.constant_torque", "facet": "ambient"}
    assert spec.parse({**sweep(grid=grid), "plot": chosen}, "s.yaml").plot == {**chosen, "y": None}
    with pytest.raises(SweepError, match=r"s.yaml.plot: ambient vary but are not plotted"):
        spec.parse({**sweep(grid=grid), "plot": {"x": "steps[1].load.constant_torque"}}, "s.yaml")
    with pytest.raises(SweepError, match=r"s.yaml.plot.metrics\[0\]: unknown metric 'faults'"):
        spec.parse({**sweep(grid=grid), "plot": {"metrics": ["faults"]}}, "s.yaml")
    with pytest.raises(SweepError, match=r"s.yaml.plot.y: 'ambience' is not a swept axis"):
        spec.parse({**sweep(grid=grid), "plot": {"x": "ambient", "y": "ambience"}}, "s.yaml")
    assert spec.parse({**sweep(grid={"ambient": [10.0]}), "plot": {}}, "s.yaml").plot is None  # nothing varies


def test_the_command_reports_a_bad_file_and_lists_the_runs(tmp_path, capsys):
    path = tmp_path / "bad.yaml"
    path.write_text(yaml.safe_dump(sweep(grid={"ambient": ["warm"]})))
    assert cli.main(["sweep", str(path)]) == 2
    assert f"twm sweep: {path}.grid[ambient][0]: must be a finite number" in capsys.readouterr().err
    path.write_text(yaml.safe_dump(sweep(grid={"ambient": [10.0, 20.0]})))
    assert cli.main(["sweep", str(path), "--show"]) == 0
    lines = capsys.readouterr().out.splitlines()
    ids = [r.id for r in spec.load(path).runs]
    assert [line.split()[:2] for line in lines] == [["0", ids[0]], ["1", ids[1]]] and "ambient=20.0" in lines[1]


def test_the_command_reports_a_scheduler_it_cannot_reach(tmp_path, capsys):
    path = tmp_path / "s.yaml"
    path.write_text(yaml.safe_dump(sweep(grid={"ambient": [10.0]})))
    assert cli.main(["sweep", str(path), "--scheduler", "nowhere", "-o", str(tmp_path / "out"), "--no-progress"]) == 1
    assert "twm sweep: no Dask scheduler at 'nowhere'" in capsys.readouterr().err
    assert not (tmp_path / "out" / "runs").exists()


def test_the_shipped_example_sweeps_the_tracking_gain_against_load_and_ambient():
    s = spec.load(ROOT / "sweeps" / "amplitude_hold_gain.yaml")
    assert s.axes == ["driver.tracking.amplitude_gain_hz_per_s", "steps[1].load.constant_torque", "ambient"]
    assert len(s.runs) == 5 * 4 * 3 and {r.scenario.duration for r in s.runs} == {10.0}
    assert s.plot["x"] == "driver.tracking.amplitude_gain_hz_per_s" and s.plot["facet"] == "ambient"
    assert {r.metrics.window for r in s.runs} == {(5.0, 10.0)}
