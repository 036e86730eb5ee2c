"""Make bags/example/: a short recorded run (the shipped scenario `example`, headless) kept in the repository
for the replay and view tests and as an example. Run from the repository root after a change of the model's
or the driver's behaviour (``test_example_bag.py`` runs the scenario again and requires the bag's states):

    .venv/bin/python bags/make_example_bag.py

It runs the scenario in the in-process engine (the states of a run on the graph, bit for bit) into a temporary
run directory, then replaces bags/example/ with the run's bag (a rosbag2 directory: metadata.yaml +
example_0.mcap, renamed from bag/) and bags/example.yaml (how it was made).
"""

import argparse
import pathlib
import shutil
import sys
import tempfile

import yaml

from twm_tools import scenario
from twm_tools.bag_reader import Bag
from twm_tools.bag_writer import repair
from twm_tools.engine import Engine

HERE = pathlib.Path(__file__).resolve().parent
TARGET = HERE / "example"
LIMIT = 5_000_000  # bytes


def main():
    argparse.ArgumentParser(description=__doc__.split("\n\n")[0]).parse_args()
    s = scenario.load("example")
    with tempfile.TemporaryDirectory(prefix="twm-example-") as tmp:
        result = Engine(s, run_dir=pathlib.Path(tmp) / "run", progress=True).run()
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
        "duration_s": s.duration, "messages": report.messages, "mcap_bytes": size,
        "model_parameters": run_info["model_parameters"], "driver_parameters": run_info["driver_parameters"],
    }, sort_keys=False))
    with Bag(TARGET) as bag:
        print(bag.info())
    if size > LIMIT:
        sys.exit(f"bags/example is {size / 1e6:.1f} MB, over the {LIMIT / 1e6:.0f} MB limit: shorten the scenario")


if __name__ == "__main__":
    main()
