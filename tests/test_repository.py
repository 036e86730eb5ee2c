"""The repository's entry points and README stay what newcomers are told they are."""

import os
import pathlib
import re
import subprocess

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[1]
README = (ROOT / "README.md").read_text()
MSGS = ROOT / "ros_ws" / "src" / "twm_msgs"

TOPICS = [
    "/twm/drive_command", "/twm/motor_state", "/twm/electrical_feedback", "/twm/joint_states",
    "/twm/temperature", "/twm/load_torque", "/twm/driver_command", "/twm/driver_status", "/diagnostics",
]  # fmt: skip
SERVICES = ["/twm/reset", "/twm/set_load", "/twm/inject_fault"]


def readme_table_rows():
    return [line for line in README.splitlines() if line.startswith("| `/")]


@pytest.mark.parametrize("name", TOPICS + SERVICES)
def test_readme_tables_every_topic_and_service(name):
    assert any(row.startswith(f"| `{name}` |") for row in readme_table_rows()), name


def test_readme_names_every_twm_msgs_interface():
    rows = "\n".join(readme_table_rows())
    for path in sorted(MSGS.glob("msg/*.msg")) + sorted(MSGS.glob("srv/*.srv")):
        kind = path.parent.name
        assert f"`twm_msgs/{kind}/{path.stem}`" in rows, f"README lacks a table row for twm_msgs/{kind}/{path.stem}"


def test_readme_gives_the_two_commands_and_both_build_ways():
    assert "make demo" in README and "make test" in README
    assert "colcon build" in README and "make setup" in README


def test_ci_runs_make_test_and_nothing_else():
    ci = ROOT / ".ci" / "run"
    assert os.access(ci, os.X_OK)
    commands = [ln.strip() for ln in ci.read_text().splitlines() if ln.strip() and not ln.startswith("#")]
    assert commands[-1] in ("make test", "exec make test")
    assert all(c.startswith(("set ", "cd ")) for c in commands[:-1]), commands


def test_makefile_targets_exist():
    targets = set(re.findall(r"^([a-z]+):", (ROOT / "Makefile").read_text(), flags=re.M))
    assert {"setup", "test", "demo", "lint", "lock", "clean"} <= targets


def test_make_demo_runs_twm_demo_after_setup():
    """`make demo` is `twm demo` (the job itself is tested by twm_tools' tests; a dry run here)."""
    env = {k: v for k, v in os.environ.items() if not k.startswith("MAKE")}
    r = subprocess.run(["make", "-n", "demo"], cwd=ROOT, capture_output=True, text=True, env=env, timeout=60)
    assert r.returncode == 0, r.stderr
    lines = r.stdout.splitlines()
    assert any("scripts/setup.sh" in line for line in lines), r.stdout
    assert lines[-1].rstrip().endswith("twm demo"), r.stdout


def test_make_maps_fills_the_cache_a_node_started_by_hand_reads():
    """`make maps` names no cache directory of its own, so it fills the default one (map_cache.cache_dir)."""
    env = {k: v for k, v in os.environ.items() if not k.startswith("MAKE")}
    r = subprocess.run(["make", "-n", "maps"], cwd=ROOT, capture_output=True, text=True, env=env, timeout=60)
    assert r.returncode == 0, r.stderr
    assert "twm maps build" in r.stdout.splitlines()[-1], r.stdout
    assert "TWM_MAP_CACHE" not in r.stdout and "XDG_CACHE_HOME" not in r.stdout, r.stdout


def test_ruff_is_configured_in_exactly_one_place():
    places = [p.name for p in (ROOT / "ruff.toml", ROOT / ".ruff.toml") if p.exists()]
    places += ["pyproject.toml"] if "[tool.ruff" in (ROOT / "pyproject.toml").read_text() else []
    for sub in (ROOT / "ros_ws" / "src").glob("*/pyproject.toml"):
        if "[tool.ruff" in sub.read_text():
            places.append(str(sub.relative_to(ROOT)))
    assert places == ["pyproject.toml"], places


def test_no_issue_numbers_in_the_code():
    """Code and its comments say what and why, not which tracker item asked for it (history goes to docs/)."""
    files = subprocess.run(["git", "ls-files", "*.py", "*.yaml", "*.toml", "*.cfg", "*.xml", "Makefile", "*.msg",
                            "*.srv"], cwd=ROOT, capture_output=True, text=True, check=True).stdout.split()
    pattern = re.compile(r"\bissue\s*#?\d+|\brequirement\s+\d+", re.IGNORECASE)
    found = [f"{name}:{i}" for name in files for i, line in enumerate((ROOT / name).read_text().splitlines(), 1)
             if pattern.search(line)]
    assert not found, found
