"""twm_msgs: the CMake package lists every interface, and the installed build matches the sources."""

import importlib
import json
import pathlib
import re

import pytest
from catkin_pkg.package import parse_package

ROOT = pathlib.Path(__file__).resolve().parents[1]
PKG = ROOT / "ros_ws" / "src" / "twm_msgs"
MSGS = sorted(PKG.glob("msg/*.msg"))
SRVS = sorted(PKG.glob("srv/*.srv"))
IDS = lambda paths: [p.stem for p in paths]  # noqa: E731

FIELD = re.compile(r"^\s*([A-Za-z][\w/]*(?:\[\d*\])?)\s+([a-z]\w*)\s*(=\s*(\S+))?")


def parse_section(text):
    """(fields, constants) of one .msg section: fields as {name: type}, constants as {NAME: value text}."""
    fields, constants = {}, {}
    for line in text.splitlines():
        line = line.split("#", 1)[0]
        m = re.match(r"^\s*(\w+)\s+([A-Z][A-Z0-9_]*)\s*=\s*(\S+)", line)
        if m:
            constants[m.group(2)] = m.group(3)
            continue
        m = FIELD.match(line)
        if m:
            fields[m.group(2)] = m.group(1)
    return fields, constants


def test_there_are_interfaces():
    assert len(MSGS) >= 5 and len(SRVS) >= 3


def test_cmakelists_lists_exactly_the_interface_files():
    cmake = (PKG / "CMakeLists.txt").read_text()
    listed = set(re.findall(r'"((?:msg|srv)/\w+\.(?:msg|srv))"', cmake))
    on_disk = {p.relative_to(PKG).as_posix() for p in MSGS + SRVS}
    assert listed == on_disk


def test_manifest_is_an_interface_package_with_its_dependencies():
    pkg = parse_package(str(PKG / "package.xml"))
    pkg.validate()
    assert pkg.package_format == 3
    assert pkg.get_build_type() == "ament_cmake"
    assert "rosidl_interface_packages" in [g.name for g in pkg.member_of_groups]
    buildtool = {d.name for d in pkg.buildtool_depends}
    assert {"ament_cmake", "rosidl_default_generators"} <= buildtool
    assert "rosidl_default_runtime" in {d.name for d in pkg.exec_depends}
    # every package a .msg/.srv refers to is a build and exec dependency
    used = set()
    for p in MSGS + SRVS:
        used |= set(re.findall(r"^\s*(\w+)/\w+", p.read_text(), flags=re.M))
    assert used, "expected std_msgs/Header at least"
    cmake = (PKG / "CMakeLists.txt").read_text()
    for dep in used:
        assert dep in {d.name for d in pkg.build_depends} and dep in {d.name for d in pkg.exec_depends}, dep
        assert f"find_package({dep} REQUIRED)" in cmake, dep
        assert re.search(rf"DEPENDENCIES[^)]*\b{dep}\b", cmake), dep


def _check_against_source(cls, text):
    fields, constants = parse_section(text)
    installed = cls.get_fields_and_field_types()
    assert list(installed) == list(fields), "installed twm_msgs is stale: run `make setup`"
    for name, value in constants.items():
        got = getattr(cls, name)
        assert got == (value.lower() == "true" if value in ("true", "false") else type(got)(value)), name


@pytest.mark.parametrize("path", MSGS, ids=IDS(MSGS))
def test_installed_message_matches_source(path):
    cls = getattr(importlib.import_module("twm_msgs.msg"), path.stem)
    _check_against_source(cls, path.read_text())


@pytest.mark.parametrize("path", SRVS, ids=IDS(SRVS))
def test_installed_service_matches_source(path):
    srv = getattr(importlib.import_module("twm_msgs.srv"), path.stem)
    request, response = path.read_text().split("\n---", 1)
    _check_against_source(srv.Request, request)
    _check_against_source(srv.Response, response)


@pytest.mark.parametrize("path", MSGS, ids=IDS(MSGS))
def test_message_serialises_and_deserialises(path):
    from rclpy.serialization import deserialize_message, serialize_message

    cls = getattr(importlib.import_module("twm_msgs.msg"), path.stem)
    msg = cls()
    for name, typ in cls.get_fields_and_field_types().items():
        if typ == "double":
            setattr(msg, name, 1.5)
        elif typ.startswith("sequence<double"):
            setattr(msg, name, [0.5, -2.0])
        elif typ == "string":
            setattr(msg, name, "x")
    msg.header.frame_id = "round-trip"
    data = serialize_message(msg)
    assert isinstance(data, bytes) and len(data) > 0
    assert deserialize_message(data, cls) == msg


@pytest.mark.parametrize("path", MSGS + SRVS, ids=IDS(MSGS + SRVS))
def test_type_description_with_hash_is_installed(path):
    """share/twm_msgs/<msg|srv>/<T>.json carries the RIHS01 type hash the MCAP recorder writes."""
    from ament_index_python.packages import get_package_share_directory

    share = pathlib.Path(get_package_share_directory("twm_msgs"))
    desc = json.loads((share / path.parent.name / f"{path.stem}.json").read_text())
    hashes = [h["hash_string"] for h in desc["type_hashes"]]
    assert hashes and all(h.startswith("RIHS01_") for h in hashes)
    assert (share / path.parent.name / path.name).read_text() == path.read_text()
