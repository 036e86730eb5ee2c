"""twm_model-specific packaging: the physics core's data files ship with the package."""

import os
import pathlib
import runpy
import subprocess
import sys
from unittest import mock

import setuptools

PKG_DIR = pathlib.Path(__file__).resolve().parents[1]


def _setup_kwargs():
    captured = {}
    cwd = os.getcwd()
    os.chdir(PKG_DIR)
    try:
        with mock.patch.object(setuptools, "setup", lambda **kw: captured.update(kw)):
            runpy.run_path(str(PKG_DIR / "setup.py"), run_name="__main__")
    finally:
        os.chdir(cwd)
    return captured


def test_reference_data_and_presets_are_package_data():
    data = _setup_kwargs()["package_data"]["twm_model"]
    assert "physics/data/reference/*.csv" in data
    assert "physics/structure/presets/*.yaml" in data


def test_package_data_files_that_exist_are_matched():
    patterns = _setup_kwargs()["package_data"]["twm_model"]
    src = PKG_DIR / "twm_model"
    for sub, suffix in (("physics/data/reference", ".csv"), ("physics/structure/presets", ".yaml")):
        for f in (src / sub).glob(f"*{suffix}"):
            rel = f.relative_to(src).as_posix()
            assert any(pathlib.PurePosixPath(rel).match(p) for p in patterns), rel


def test_importing_the_package_does_not_pull_in_ros():
    """`import twm_model` must stay usable without ROS (the physics core never imports rclpy)."""
    code = "import sys, twm_model; bad = [m for m in sys.modules if m == 'rclpy' or m.endswith('_msgs')]; print(bad)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip() == "[]"
