"""`make setup` (scripts/setup.sh): loud failures on missing prerequisites, and nothing left to do after it ran."""

import os
import pathlib
import subprocess
import sys

ROOT = pathlib.Path(__file__).resolve().parents[1]
SETUP = ROOT / "scripts" / "setup.sh"


def run_setup(*args, **env):
    clean = {k: v for k, v in os.environ.items() if k not in ("_ROS_WHEELS_BOOTSTRAP_COMPLETE", "LD_LIBRARY_PATH")}
    clean.update(env)
    return subprocess.run(["bash", str(SETUP), *args], capture_output=True, text=True, env=clean, timeout=120)


def test_prerequisites_pass_here():
    r = run_setup("--check-prereqs")
    assert r.returncode == 0, r.stderr
    assert "prerequisites" in r.stdout and ": ok" in r.stdout


def test_missing_cmake_fails_loudly():
    r = run_setup("--check-prereqs", CMAKE="/nonexistent/cmake")
    assert r.returncode != 0
    assert "ERROR: cmake not found" in r.stderr
    assert "apt-get install cmake" in r.stderr


def test_missing_cxx_compiler_fails_loudly():
    r = run_setup("--check-prereqs", CXX="/nonexistent/g++")
    assert r.returncode != 0
    assert "C++ compiler '/nonexistent/g++' not found" in r.stderr


def test_missing_c_compiler_fails_loudly():
    r = run_setup("--check-prereqs", CC="/nonexistent/gcc")
    assert r.returncode != 0
    assert "C compiler '/nonexistent/gcc' not found" in r.stderr


def test_missing_python_headers_fail_loudly(tmp_path):
    # A Python that reports itself as this one but has no Python.h.
    fake = tmp_path / "python3"
    fake.write_text(
        "#!/bin/sh\n"
        'case "$*" in *Python.h*) exit 1 ;; esac\n'
        f'exec "{sys.base_prefix}/bin/python3" "$@"\n'
    )
    fake.chmod(0o755)
    r = run_setup("--check-prereqs", PYTHON=str(fake))
    assert r.returncode != 0
    assert "Python headers (Python.h)" in r.stderr and "-dev" in r.stderr


def test_unsupported_python_fails_loudly(tmp_path):
    fake = tmp_path / "python3"
    fake.write_text("#!/bin/sh\necho 3.9\n")
    fake.chmod(0o755)
    r = run_setup("--check-prereqs", PYTHON=str(fake))
    assert r.returncode != 0
    assert "needs CPython 3.11, 3.12 or 3.13" in r.stderr


def test_after_setup_every_step_is_up_to_date():
    """What a second `make setup` would skip: the stamps written by the first one match their inputs."""
    r = run_setup("--check")
    assert r.returncode == 0, r.stdout + r.stderr
    for step in ("Python packages (requirements.lock): up to date", "twm_msgs: up to date", "project packages ("):
        assert step in r.stdout
    assert "NOT up to date" not in r.stdout


def test_lock_pins_every_package_exactly():
    lines = [ln for ln in (ROOT / "requirements" / "requirements.lock").read_text().splitlines() if ln.strip()]
    pins = [ln for ln in lines if not ln.startswith("#")]
    assert len(pins) > 50
    for ln in pins:
        name, sep, version = ln.partition("==")
        assert sep and name and version and not any(c in version for c in "<>*,; "), ln
    names = {ln.partition("==")[0].lower() for ln in pins}
    for direct in ("ros-rclpy", "ros-rmw-fastrtps-cpp", "numpy", "scipy", "mcap", "mcap-ros2-support", "rerun-sdk"):
        assert direct in names, direct
