"""Make bags/example/: a short recorded run (the shipped scenario `example`, headless stepping) kept in the
repository for the replay and view tests and as an example. Run from the repository root:

    .venv/bin/python bags/make_example_bag.py

It runs the scenario into a temporary run directory, then replaces bags/example/ with the run's bag (a
rosbag2 directory: metadata.yaml + example_0.mcap, renamed from bag/) and bags/example.yaml (how it was made,
with a fingerprint of the model and driver code: test_example_bag.py compares states only for that code).

While others have uncommitted model/driver changes in the tree, make it from a clean checkout of HEAD:

    git worktree add /tmp/twm-head HEAD
    .venv/bin/python bags/make_example_bag.py --src /tmp/twm-head/ros_ws/src
    git worktree remove /tmp/twm-head
"""

import argparse
import hashlib
import os
import pathlib
import shutil
import sys
import tempfile

import yaml

from twm_tools import scenario
from twm_tools.bag_reader import Bag
from twm_tools.bag_writer import repair
from twm_tools.scenario_runner import ScenarioRunner

HERE = pathlib.Path(__file__).resolve().parent
TARGET = HERE / "example"
LIMIT = 5_000_000  # bytes
# the code whose behaviour the bag records: a change here makes the bag's states stale
SRC = HERE.parent / "ros_ws" / "src"


def sources(src=SRC):
    return [pathlib.Path(src) / "twm_model" / "twm_model", pathlib.Path(src) / "twm_driver_emu" / "twm_driver_emu"]


def code_fingerprint(src=SRC) -> str:
    """sha256 over the model's and driver's sources, presets and configs (not caches)."""
    digest = hashlib.sha256()
    for root in sources(src):
        for path in sorted(root.rglob("*")):
            if path.is_file() and path.suffix in (".py", ".yaml", ".csv") and "__pycache__" not in path.parts:
                digest.update(str(path.relative_to(root.parent)).encode())
                digest.update(path.read_bytes())
    return digest.hexdigest()


def uncommitted_sources(src=SRC) -> list[str]:
    """Files of the model/driver sources that differ from git HEAD (the bag would record code nobody has)."""
    import subprocess

    try:
        out = subprocess.run(["git", "status", "--porcelain", "--", *map(str, sources(src))], cwd=pathlib.Path(src),
                             capture_output=True, text=True, check=True).stdout
    except (OSError, subprocess.CalledProcessError):
        return []
    return [line[3:] for line in out.splitlines() if line.strip() and "__pycache__" not in line]


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--src", default=str(SRC), help="ros_ws/src whose twm_model and twm_driver_emu to run")
    args = parser.parse_args()
    src = pathlib.Path(args.src).resolve()
    if src != SRC:  # run that checkout's model and driver (this process and the node processes it starts)
        paths = [str(src / "twm_model"), str(src / "twm_driver_emu")]
        os.environ["PYTHONPATH"] = os.pathsep.join(paths + [p for p in [os.environ.get("PYTHONPATH")] if p])
        sys.path[:0] = paths
    dirty = uncommitted_sources(src)
    if dirty:
        print("warning: the model/driver sources differ from git HEAD; the bag will record that code, and its "
              "fingerprint will not match a clean checkout:\n  " + "\n  ".join(dirty[:10]), file=sys.stderr)
    s = scenario.load("example")
    with tempfile.TemporaryDirectory(prefix="twm-example-") as tmp:
        result = ScenarioRunner(s, mode="stepping", run_dir=pathlib.Path(tmp) / "run", progress=True).run()
        if TARGET.exists():
            shutil.rmtree(TARGET)
        TARGET.mkdir()
        # the bag directory is renamed: its file becomes example_0.mcap, listed so in metadata.yaml
        shutil.copy(result.bag / "bag_0.mcap", TARGET / "example_0.mcap")
        shutil.copy(result.bag / "metadata.yaml", TARGET / "metadata.yaml")
        # re-index and rewrite metadata.yaml (and the rosbag2 record) for the new file name; custom data is kept
        report = repair(TARGET, backup=False)
        run_info = yaml.safe_load((result.run_dir / "run.yaml").read_text())
    size = (TARGET / "example_0.mcap").stat().st_size
    (HERE / "example.yaml").write_text(yaml.safe_dump({
        "made_by": "bags/make_example_bag.py", "scenario": "example", "mode": "stepping",
        "code_fingerprint": code_fingerprint(src),
        "duration_s": s.duration, "messages": report.messages, "mcap_bytes": size,
        "model_parameters": run_info["model_parameters"], "driver_parameters": run_info["driver_parameters"],
    }, sort_keys=False))
    with Bag(TARGET) as bag:
        print(bag.info())
    if size > LIMIT:
        sys.exit(f"bags/example is {size / 1e6:.1f} MB, over the {LIMIT / 1e6:.0f} MB limit: shorten the scenario")


if __name__ == "__main__":
    main()
