"""Every ament_python package's ROS manifest and setup files agree with each other and with ament_python
conventions (parametrised over ``ros_ws/src/*/setup.py``)."""

import configparser
import importlib
import os
import pathlib
import runpy
from unittest import mock

import pytest
import setuptools
from catkin_pkg.package import parse_package

SRC = pathlib.Path(__file__).resolve().parents[1] / "ros_ws" / "src"
PACKAGES = sorted(p.parent.name for p in SRC.glob("*/setup.py"))


@pytest.fixture(scope="module", params=PACKAGES)
def package(request):
    """(package directory, its parsed package.xml, the keyword arguments its setup.py passes to setup())."""
    pkg_dir = SRC / request.param
    captured = {}
    cwd = os.getcwd()
    os.chdir(pkg_dir)
    try:
        with mock.patch.object(setuptools, "setup", lambda **kw: captured.update(kw)):
            runpy.run_path(str(pkg_dir / "setup.py"), run_name="__main__")
    finally:
        os.chdir(cwd)
    assert captured, f"{request.param}/setup.py did not call setuptools.setup()"
    return pkg_dir, parse_package(str(pkg_dir / "package.xml")), captured


def test_manifest_is_valid_format_3_ament_python(package):
    pkg_dir, manifest, _ = package
    manifest.validate()  # raises InvalidPackage on a malformed manifest
    assert manifest.package_format == 3
    assert manifest.name == pkg_dir.name
    assert manifest.get_build_type() == "ament_python"


def test_setup_py_matches_manifest(package):
    _, manifest, setup_kwargs = package
    assert setup_kwargs["name"] == manifest.name
    assert setup_kwargs["version"] == manifest.version
    assert setup_kwargs["license"] == manifest.licenses[0]
    assert setup_kwargs["maintainer_email"] == manifest.maintainers[0].email


def test_ament_index_marker_and_manifest_are_installed(package):
    pkg_dir, _, setup_kwargs = package
    name = pkg_dir.name
    assert (pkg_dir / "resource" / name).is_file()
    data_files = {dest: list(files) for dest, files in setup_kwargs["data_files"]}
    assert f"resource/{name}" in data_files["share/ament_index/resource_index/packages"]
    assert "package.xml" in data_files[f"share/{name}"]
    for files in data_files.values():
        for f in files:
            assert (pkg_dir / f).is_file(), f"data file {f} does not exist"


def test_scripts_install_where_ros2_run_looks(package):
    pkg_dir = package[0]
    cfg = configparser.ConfigParser()
    cfg.read(pkg_dir / "setup.cfg")
    assert cfg["develop"]["script_dir"] == f"$base/lib/{pkg_dir.name}"
    assert cfg["install"]["install_scripts"] == f"$base/lib/{pkg_dir.name}"


def test_every_module_is_in_an_installed_package(package):
    pkg_dir, _, setup_kwargs = package
    packages = set(setup_kwargs["packages"])
    assert pkg_dir.name in packages
    for py in (pkg_dir / pkg_dir.name).rglob("*.py"):
        if "__pycache__" in py.parts:
            continue
        module_package = ".".join(py.parent.relative_to(pkg_dir).parts)
        assert module_package in packages, f"{py.relative_to(pkg_dir)} would be missing from a colcon install"


def test_console_scripts_point_at_callables(package):
    for spec in package[2].get("entry_points", {}).get("console_scripts", []):
        name, target = (s.strip() for s in spec.split("="))
        module, func = target.split(":")
        assert callable(getattr(importlib.import_module(module), func)), spec


def test_found_through_the_ament_index(package):
    from ament_index_python.packages import get_package_share_directory

    name = package[0].name
    share = pathlib.Path(get_package_share_directory(name))
    assert (share / "package.xml").is_file()
    assert parse_package(str(share / "package.xml")).name == name
