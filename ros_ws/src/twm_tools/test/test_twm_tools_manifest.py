"""This package's ROS manifest and setup files agree with each other and with ament_python conventions.

Self-contained (the same file sits in every ament_python package of twm-emu) so it also runs under
`colcon test` in a stock ROS 2 installation.
"""

import configparser
import os
import pathlib
import runpy
from unittest import mock

import pytest
import setuptools
from catkin_pkg.package import parse_package

PKG_DIR = pathlib.Path(__file__).resolve().parents[1]
NAME = PKG_DIR.name


@pytest.fixture(scope="module")
def manifest():
    return parse_package(str(PKG_DIR / "package.xml"))


@pytest.fixture(scope="module")
def setup_kwargs():
    """The keyword arguments setup.py passes to setuptools.setup, captured without running setuptools."""
    captured = {}
    cwd = os.getcwd()
    os.chdir(PKG_DIR)
    try:
        with mock.patch.object(setuptools, "setup", lambda **kw: captured.update(kw)):
            runpy.run_path(str(PKG_DIR / "setup.py"), run_name="__main__")
    finally:
        os.chdir(cwd)
    assert captured, "setup.py did not call setuptools.setup()"
    return captured


def test_manifest_is_valid_format_3_ament_python(manifest):
    manifest.validate()  # raises InvalidPackage on a malformed manifest
    assert manifest.package_format == 3
    assert manifest.name == NAME
    assert manifest.get_build_type() == "ament_python"


def test_setup_py_matches_manifest(manifest, setup_kwargs):
    assert setup_kwargs["name"] == manifest.name
    assert setup_kwargs["version"] == manifest.version
    assert setup_kwargs["license"] == manifest.licenses[0]
    assert setup_kwargs["maintainer_email"] == manifest.maintainers[0].email


def test_ament_index_marker_and_manifest_are_installed(setup_kwargs):
    assert (PKG_DIR / "resource" / NAME).is_file()
    data_files = {dest: list(files) for dest, files in setup_kwargs["data_files"]}
    assert f"resource/{NAME}" in data_files["share/ament_index/resource_index/packages"]
    assert "package.xml" in data_files[f"share/{NAME}"]
    for files in data_files.values():
        for f in files:
            assert (PKG_DIR / f).is_file(), f"data file {f} does not exist"


def test_scripts_install_where_ros2_run_looks():
    cfg = configparser.ConfigParser()
    cfg.read(PKG_DIR / "setup.cfg")
    assert cfg["develop"]["script_dir"] == f"$base/lib/{NAME}"
    assert cfg["install"]["install_scripts"] == f"$base/lib/{NAME}"


def test_every_module_is_in_an_installed_package(setup_kwargs):
    packages = set(setup_kwargs["packages"])
    assert NAME in packages
    src = PKG_DIR / NAME
    for py in src.rglob("*.py"):
        if "__pycache__" in py.parts:
            continue
        package = ".".join(py.parent.relative_to(PKG_DIR).parts)
        assert package in packages, f"{py.relative_to(PKG_DIR)} would be missing from a colcon install"


def test_console_scripts_point_at_callables(setup_kwargs):
    import importlib

    for spec in setup_kwargs.get("entry_points", {}).get("console_scripts", []):
        name, target = (s.strip() for s in spec.split("="))
        module, func = target.split(":")
        assert callable(getattr(importlib.import_module(module), func)), spec


def test_found_through_the_ament_index():
    from ament_index_python.packages import get_package_share_directory

    share = pathlib.Path(get_package_share_directory(NAME))
    assert (share / "package.xml").is_file()
    assert parse_package(str(share / "package.xml")).name == NAME
