"""The pure (ROS-free) drive-electronics logic of twm_driver_emu.

:class:`Driver` is the state machine and control laws; :func:`load_config` reads a per-motor
configuration from ``twm_driver_emu/config/<preset>.yaml``. Inputs and outputs are SI values
(:class:`Feedback`, :class:`Command` in; :class:`~.output_stage.Applied`, :class:`Status` out).
"""

from .config import DriverConfig, available_presets, load_config
from .constants import FAULT_NAMES, STATE_NAMES, Fault, Injection, SpeedMode, State, TrackingMode, fault_names
from .core import Command, Driver, Feedback, Status
from .output_stage import Applied

__all__ = [
    "Applied", "Command", "Driver", "DriverConfig", "FAULT_NAMES", "Fault", "Feedback", "Injection", "STATE_NAMES",
    "SpeedMode", "State", "Status", "TrackingMode", "available_presets", "fault_names", "load_config",
]
