"""The installed ``twm`` console script, for tests that run it as a user would (not a test itself)."""

import os
import shutil
import subprocess
import sys


def twm_executable() -> str:
    """The `twm` script: next to this Python (venv), where `ros2 run` looks (colcon), or on PATH."""
    from ament_index_python.packages import get_package_prefix

    candidates = [
        shutil.which("twm", path=os.path.dirname(sys.executable)),
        shutil.which("twm", path=os.path.join(get_package_prefix("twm_tools"), "lib", "twm_tools")),
        shutil.which("twm"),
    ]
    exe = next((c for c in candidates if c), None)
    assert exe, "the twm console script is installed neither next to this Python, nor in lib/twm_tools, nor on PATH"
    return exe


def run_twm(*args, timeout=60, **kwargs) -> subprocess.CompletedProcess:
    """Run `twm ARGS...` to completion, text output captured."""
    return subprocess.run([twm_executable(), *map(str, args)], capture_output=True, text=True, timeout=timeout,
                          **kwargs)
