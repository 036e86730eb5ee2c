"""Malformed scenario files: ``twm run FILE`` answers each with one line naming the file, the step or field and
the reason, exit code 2, no traceback, before anything starts (no node, no map, no run directory)."""

import math
import resource
import subprocess
import sys
import time

import pytest
import yaml

from twm_tools import cli
from twm_tools.commands import run as run_command

HEAD = "schema: twm-scenario/1\nname: bad\n"
STEPS = "steps:\n  - {enable: true, speed: 5.0, wait: 1.0}\n"


def scenario(**top):
    doc = {"schema": "twm-scenario/1", "name": "bad", "steps": [{"enable": True, "speed": 5.0, "wait": 1.0}]}
    doc.update(top)
    return yaml.safe_dump(doc, sort_keys=False).encode()


def steps(*items):
    return scenario(steps=list(items))


#: (id, file content, what the one line must name)
MALFORMED = [
    ("unknown model preset", scenario(model={"preset": "usr61"}), "twm_model.preset = 'usr61'"),
    ("unknown driver preset", scenario(driver={"preset": "usr61"}), "twm_driver.preset = 'usr61'"),
    ("duration 1e12", scenario(duration=1.0e12), "duration = 1e+12: outside (0, 86400] s"),
    ("duration inf", (HEAD + "duration: .inf\n" + STEPS).encode(), "duration = inf: must be finite"),
    ("at nan", steps({"enable": True}, {"at": math.nan, "speed": 1.0}), "step 1/at = nan: must be finite"),
    ("at after a day", steps({"enable": True}, {"at": 90000.0}), "step 1/at = 90000: outside [0, 86400] s"),
    ("wait inf", (HEAD + "steps:\n  - {enable: true, wait: .inf}\n").encode(), "step 0/wait = inf"),
    ("waits beyond a day", steps({"wait": 80000.0}, {"wait": 80000.0}), "steps: they end at 160000 s"),
    ("binary garbage", b"\x89PNG\r\n\x1a\n\x00\x00\x00\rIHDR\xff\xfe" * 40, "not a text file (byte 0x89 at offset 0"),
    ("latin-1 text", (HEAD + STEPS + "description: caf\xe9\n").encode("latin-1"), "not a text file (byte 0xe9"),
    ("nan speed", steps({"enable": True, "speed": math.nan, "wait": 1.0}), "step 0/speed = nan: must be finite"),
    ("speed 1e9", steps({"enable": True, "speed": 1e9, "wait": 1.0}), "step 0/speed = 1e+09: outside [-100, 100]"),
    ("direction 5", steps({"enable": True, "direction": 5, "wait": 1.0}), "step 0/direction = 5: one of -1, 1"),
    ("duplicate key", (HEAD + "steps:\n  - {enable: true, speed: 5.0, speed: 7.0, wait: 1.0}\n").encode(),
     "key 'speed' given twice"),
    ("duplicate top key", (HEAD + STEPS + "name: again\n").encode(), "line 5, column 1: key 'name' given twice"),
    ("wrong-typed model parameter", scenario(model={"ambient_temperature": "warm"}),
     "model.ambient_temperature = 'warm': must be a number"),
    ("misspelt start parameter", scenario(model={"ambiant_temperature": 30.0}),
     "model.ambiant_temperature: unknown (did you mean 'ambient_temperature'?)"),
    ("unknown model_params key at 0", steps({"enable": True, "model_params": {"coolng": "natural"}, "wait": 1.0}),
     "step 0/model_params.coolng: unknown (did you mean 'cooling'?)"),
    ("misspelt driver parameter", scenario(driver={"comand_timeout": 1.0}), "did you mean 'command_timeout'?"),
    ("ambient -300", steps({"enable": True, "ambient": -300.0, "wait": 1.0}), "step 0/ambient = -300: outside"),
    ("load 1e308", steps({"enable": True, "load": {"constant_torque": 1e308}, "wait": 1.0}),
     "step 0/load.constant_torque = 1e+308: outside [-5, 5] N m"),
    ("noise 1e200", steps({"enable": True, "fault": {"inject": "sensor_noisy", "magnitude": 1e200}, "wait": 1.0}),
     "step 0/fault.magnitude (sensor_noisy: noise std) = 1e+200"),
    ("driver efficiency 0", scenario(driver={"supply.efficiency": 0.0}), "supply.efficiency = 0: outside (0, 1]"),
    ("encoder counts 0", scenario(driver={"speed_loop.encoder_counts_per_rev": 0}), "encoder_counts_per_rev = 0"),
    ("read-only driver parameter later", steps({"enable": True, "wait": 1.0}, {"driver_params": {"noise_seed": 3}}),
     "step 1/driver_params: noise_seed is read-only"),
    ("start-up model parameter later", steps({"enable": True, "wait": 1.0}, {"model_params": {"physics_rate": 2e3}}),
     "step 1/model_params.physics_rate: physics_rate is fixed at start-up"),
    ("unknown top key", scenario(stepz=[]), "stepz: unknown (did you mean 'steps'?)"),
    ("top level a list", b"- {enable: true}\n", "must be a mapping of schema, name"),
    ("empty file", b"", "must be a mapping of schema, name"),
    ("alias", (HEAD + "x: &a [1]\nsteps: *a\n").encode(), "aliases (*name) are not allowed"),
    ("invalid yaml", (HEAD + "steps: [unclosed\n").encode(), "not valid YAML: line"),
    ("a step that is no mapping", steps({"enable": True, "wait": 1.0}, 5), "step 1/must be a mapping"),
    ("fixed frequency off band", steps({"enable": True, "tracking": "fixed_frequency", "fixed_frequency": 50e3,
                                        "wait": 1.0}), "step 0/fixed_frequency = 50000: outside 0 or [38500, 45000]"),
    ("too large", HEAD.encode() + b"#" * (2 << 20), "bytes: larger than the 1048576 bytes"),
]


@pytest.fixture
def no_runs(monkeypatch, tmp_path):
    """A run that starts is a failure of the check (and would not end for some of these files)."""
    monkeypatch.chdir(tmp_path)

    def started(*args, **kwargs):
        raise AssertionError("the run started: the file was accepted")

    monkeypatch.setattr(run_command, "make_runner", started)


@pytest.mark.parametrize(("content", "expected"), [m[1:] for m in MALFORMED], ids=[m[0] for m in MALFORMED])
def test_a_malformed_file_gets_one_line_naming_file_field_and_reason(content, expected, tmp_path, capsys, no_runs):
    path = tmp_path / "bad.yaml"
    path.write_bytes(content)
    started = time.monotonic()
    code = cli.main(["run", str(path)])
    elapsed = time.monotonic() - started
    out, err = capsys.readouterr()
    assert code == 2
    assert err.count("\n") == 1 and err.startswith(f"twm run: {path}: "), err
    assert expected in err
    assert "Traceback" not in err + out and not (tmp_path / "runs").exists()
    assert elapsed < 5.0


def test_the_command_exits_2_with_one_line_before_anything_starts(tmp_path):
    """The installed command, as a user runs it: the CPU it spends on a bad file (imports included)."""
    for name, content, expected in (MALFORMED[0], MALFORMED[8], MALFORMED[13]):
        path = tmp_path / f"{name.replace(' ', '_')}.yaml"
        path.write_bytes(content)
        before = resource.getrusage(resource.RUSAGE_CHILDREN)
        out = subprocess.run([sys.executable, "-m", "twm_tools.cli", "run", str(path)], capture_output=True, text=True,
                             timeout=120, cwd=tmp_path)
        after = resource.getrusage(resource.RUSAGE_CHILDREN)
        assert out.returncode == 2, out.stderr
        assert out.stderr.count("\n") == 1 and str(path) in out.stderr and expected in out.stderr
        assert not (tmp_path / "runs").exists()
        assert (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime) < 5.0
