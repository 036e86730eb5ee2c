"""ROS 2 interface types by name: message classes, rosbag2-style message definitions and RIHS01 type hashes.

Everything comes from the installed interface packages (the ament index): the ``.msg`` files and the type
description ``.json`` files that rosidl installs under ``share/<pkg>/msg/``. No rclpy import here, so the bag
writer that uses this stays usable without a ROS graph.
"""

from __future__ import annotations

import functools
import importlib
import json
import pathlib

# rosbag2's LocalMessageDefinitionSource separates the dependencies of a ros2msg schema with this line.
DEFINITION_SEPARATOR = "=" * 80


class UnknownTypeError(LookupError):
    """A type name that no installed interface package provides."""


def normalize(type_name: str) -> str:
    """``pkg/msg/Type`` for ``pkg/msg/Type`` or ``pkg/Type``; raises ValueError on anything else."""
    parts = type_name.strip().split("/")
    if len(parts) == 2:
        parts = [parts[0], "msg", parts[1]]
    if len(parts) != 3 or not all(parts):
        raise ValueError(f"not a ROS 2 interface type name: {type_name!r} (expected pkg/msg/Type)")
    return "/".join(parts)


@functools.lru_cache(maxsize=None)
def _share(package: str) -> pathlib.Path:
    from ament_index_python.packages import PackageNotFoundError, get_package_share_directory

    try:
        return pathlib.Path(get_package_share_directory(package))
    except PackageNotFoundError:
        raise UnknownTypeError(f"interface package {package!r} is not installed") from None


def _interface_file(type_name: str, suffix: str) -> pathlib.Path:
    pkg, kind, base = normalize(type_name).split("/")
    path = _share(pkg) / kind / f"{base}{suffix}"
    if not path.is_file():
        raise UnknownTypeError(f"{normalize(type_name)}: {path} does not exist")
    return path


@functools.lru_cache(maxsize=None)
def _type_description(type_name: str) -> dict:
    return json.loads(_interface_file(type_name, ".json").read_text())


def message_class(type_name: str):
    """The Python class of a message type, e.g. ``message_class("twm_msgs/msg/MotorState")``."""
    pkg, kind, base = normalize(type_name).split("/")
    try:
        module = importlib.import_module(f"{pkg}.{kind}")
        return getattr(module, base)
    except (ImportError, AttributeError):
        raise UnknownTypeError(f"no Python class for {normalize(type_name)} (is {pkg} installed?)") from None


def type_name_of(msg_or_class) -> str:
    """``pkg/msg/Type`` of a message instance or class."""
    cls = msg_or_class if isinstance(msg_or_class, type) else type(msg_or_class)
    pkg, kind = cls.__module__.split(".")[:2]
    return f"{pkg}/{kind}/{cls.__name__}"


def type_hash(type_name: str) -> str:
    """The RIHS01 type hash rosidl computed for the type (``RIHS01_<sha256 hex>``)."""
    name = normalize(type_name)
    for entry in _type_description(name)["type_hashes"]:
        if entry["type_name"] == name:
            return entry["hash_string"]
    raise UnknownTypeError(f"{name}: no hash for it in its type description")


def dependencies(type_name: str) -> list[str]:
    """Every type the message refers to, directly or not (``pkg/msg/Type``), sorted."""
    refs = _type_description(normalize(type_name))["type_description_msg"]["referenced_type_descriptions"]
    return sorted(r["type_name"] for r in refs)


@functools.lru_cache(maxsize=None)
def message_definition(type_name: str) -> str:
    """The ``ros2msg`` schema text rosbag2 embeds in MCAP: the ``.msg`` file, then each dependency's.

    Each dependency follows a line of 80 ``=`` and ``MSG: pkg/Type`` (rosbag2's
    LocalMessageDefinitionSource), so a reader needs nothing but the file to decode every message.
    """
    parts = [_interface_file(type_name, ".msg").read_text().rstrip("\n")]
    for dep in dependencies(type_name):
        pkg, _, base = dep.split("/")
        parts.append(f"{DEFINITION_SEPARATOR}\nMSG: {pkg}/{base}\n{_interface_file(dep, '.msg').read_text().rstrip()}")
    return "\n".join(parts) + "\n"
