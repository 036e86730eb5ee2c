"""Numeric codes of the driver's states, modes, faults and fault injections, as twm_msgs defines them.

Their one definition is the constants of the interface files: ``STATE_*`` and ``FAULT_*`` of
``twm_msgs/msg/DriverStatus.msg``, ``TRACK_*`` and ``SPEED_*`` of ``msg/DriverCommand.msg`` and the request
constants of ``srv/InjectFault.srv``. The pure core must not import message packages, so this module reads
those text files where twm_msgs installed them (found through the ament index) and builds the enums from
them, without the prefixes: ``DriverStatus.STATE_TRACKING`` is ``State.TRACKING``, ``FAULT_STALL`` is
``Fault.STALL`` (the IntFlag also has ``NONE`` = 0), ``TRACK_PHASE_LOCK`` is ``TrackingMode.PHASE_LOCK``.
The names in ``DriverStatus.state_name`` and ``active_faults`` are those member names in lower case.
"""

import pathlib
import re
from enum import IntEnum, IntFlag

from ament_index_python.packages import get_package_share_directory

#: An integer constant of a ROS interface file: ``uint8 STATE_DISABLED = 0  # comment``.
CONSTANT = re.compile(r"\s*(?:u?int(?:8|16|32|64)|byte|char)\s+([A-Z][A-Z0-9_]*)\s*=\s*(-?\d+)\s*(?:#.*)?")


def interface_constants(relative_path):
    """The integer constants ``{name: value}`` of an installed twm_msgs interface file, in file order.

    Parameters
    ----------
    relative_path : str
        Below the package's share directory, e.g. ``"msg/DriverStatus.msg"``; of a ``.srv`` file the request's
        constants (those before ``---``).
    """
    path = pathlib.Path(get_package_share_directory("twm_msgs")) / relative_path
    constants = {}
    for line in path.read_text().splitlines():
        if line.strip() == "---":
            break
        match = CONSTANT.fullmatch(line)
        if match:
            constants[match[1]] = int(match[2])
    return constants


def _members(constants, prefix, source):
    members = [(name.removeprefix(prefix), value) for name, value in constants.items() if name.startswith(prefix)]
    if not members:
        raise ValueError(f"twm_msgs/{source} defines no {prefix}* constants")
    return members


_STATUS = interface_constants("msg/DriverStatus.msg")
_COMMAND = interface_constants("msg/DriverCommand.msg")

State = IntEnum("State", _members(_STATUS, "STATE_", "msg/DriverStatus.msg"), module=__name__)
State.__doc__ = "DriverStatus.state."
Fault = IntFlag("Fault", [("NONE", 0), *_members(_STATUS, "FAULT_", "msg/DriverStatus.msg")], module=__name__)
Fault.__doc__ = "DriverStatus.fault_flags bits."
TrackingMode = IntEnum("TrackingMode", _members(_COMMAND, "TRACK_", "msg/DriverCommand.msg"), module=__name__)
TrackingMode.__doc__ = "DriverCommand.tracking_mode."
SpeedMode = IntEnum("SpeedMode", _members(_COMMAND, "SPEED_", "msg/DriverCommand.msg"), module=__name__)
SpeedMode.__doc__ = "DriverCommand.speed_mode."
Injection = IntEnum("Injection", _members(interface_constants("srv/InjectFault.srv"), "", "srv/InjectFault.srv"),
                    module=__name__)
Injection.__doc__ = "InjectFault.Request.fault."

#: DriverStatus.state_name of each state.
STATE_NAMES = {state: state.name.lower() for state in State}
#: Names of the fault bits as they appear in DriverStatus.active_faults, lowest bit first.
FAULT_NAMES = {bit: bit.name.lower() for bit in sorted((f for f in Fault if f), key=int)}
_FAULT_BITS = tuple((int(bit), name) for bit, name in FAULT_NAMES.items())


def fault_names(flags):
    """The active_faults list of a fault bit mask, lowest bit first."""
    flags = int(flags)
    return [name for bit, name in _FAULT_BITS if flags & bit] if flags else []
