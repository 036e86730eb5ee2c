"""Robot files (``schema: twm-robot/1``): the joints, each on one emulated motor and its driver, and the arm.

A robot file (``robots/<name>/robot.yaml``)::

    schema: twm-robot/1
    name: two_joint_arm
    description: ...
    model: {preset: usr60}            # twm_model parameters of every motor
    driver: {preset: usr60}           # twm_driver parameters of every motor
    bridge:                           # the twm_joint node (all optional)
      joint_commands_topic: /robot_joint_commands  # the plugin's default (its source; its README says ..._command)
      joint_states_topic: /robot_joint_states
      command_timeout: 0.5            # [s] without a valid command: drives off (0: never)
      sync_timeout: 1.0               # [s, wall] lockstep: wait for a command stamped at the tick, then go on
    joints:                           # in this order in the states
      shoulder:                       # the joint's name
        motor: shoulder               # its motor: topics in /twm/<motor>/ (default: the joint's name)
        command_interface: position   # position | velocity
        gear_ratio: 20.0              # motor angle per joint angle (> 0)
        direction: 1                  # 1: the joint turns with the motor, -1: against it
        offset: 0.0                   # joint angle at motor angle 0 [rad]: the pose at start
        position_limits: [-1.7, 1.7]  # [rad] at the joint
        velocity_limit: 1.0           # [rad/s] at the joint
        encoder_counts_per_rev: 16384 # at the motor shaft (also the driver's speed loop's)
        speed_mode: via_frequency     # the driver's closed speed loop: via_frequency | via_phase | via_amplitude
        velocity_filter: 0.02         # [s] low-pass of the encoder's difference quotient
        position_loop: {kp: 2.0, ki: 0.0, tolerance: 0.002}   # [1/s], [1/s^2], [rad] (position joints)
        status: {speed_tolerance: 0.02, relative_tolerance: 0.2, persistence: 0.5}  # [rad/s], [-], [s]
        model: {}                     # this motor's twm_model parameters (over the robot's)
        driver: {}                    # this motor's twm_driver parameters
    arm:                              # optional: the links' gravity and inertia as the joints' load
      gravity: 9.81                   # [m/s^2]
      links:                          # from the base, each turned by its joint (twm_joint.core.arm)
        - {joint: shoulder, length: 0.3, mass: 0.6}          # com [m] (default length/2), inertia [kg m^2]
        - {joint: elbow, length: 0.25, mass: 0.3, payload: 0.2}   # about the com (default m l^2/12), payload [kg]

Mistakes are reported with the file and the field (:class:`RobotError`).
"""

from __future__ import annotations

import difflib
import math
import pathlib
from dataclasses import dataclass, field

import yaml

SCHEMA = "twm-robot/1"
INTERFACES = ("position", "velocity")
SPEED_MODES = ("via_frequency", "via_phase", "via_amplitude")
TOP_KEYS = ("schema", "name", "description", "model", "driver", "bridge", "joints", "arm")
BRIDGE_KEYS = ("joint_commands_topic", "joint_states_topic", "command_timeout", "sync_timeout")
JOINT_KEYS = ("motor", "command_interface", "gear_ratio", "direction", "offset", "position_limits", "velocity_limit",
              "encoder_counts_per_rev", "speed_mode", "velocity_filter", "position_loop", "status", "model", "driver")
LINK_KEYS = ("joint", "length", "mass", "com", "inertia", "payload")


class RobotError(ValueError):
    """A robot file that makes no robot: the message names the file and the field."""


@dataclass(frozen=True)
class PositionLoop:
    """Joint velocity = feedforward + ``kp`` e + ``ki`` ∫e, e the position error [rad]; below ``tolerance`` with
    no feedforward the drive idles and the motor holds by friction."""

    kp: float = 2.0  # [1/s]
    ki: float = 0.0  # [1/s^2]
    tolerance: float = 0.002  # [rad]


@dataclass(frozen=True)
class StatusLimits:
    """When a joint is not doing what it is told: its speed off the setpoint by more than ``speed_tolerance``
    [rad/s] + ``relative_tolerance`` x the setpoint, for ``persistence`` [s]."""

    speed_tolerance: float = 0.02
    relative_tolerance: float = 0.2
    persistence: float = 0.5


@dataclass(frozen=True)
class JointSpec:
    name: str
    motor: str
    command_interface: str
    gear_ratio: float
    direction: int
    offset: float
    position_limits: tuple
    velocity_limit: float
    encoder_counts_per_rev: int
    speed_mode: str
    velocity_filter: float
    position_loop: PositionLoop
    status: StatusLimits
    model: dict = field(default_factory=dict)
    driver: dict = field(default_factory=dict)


@dataclass(frozen=True)
class LinkSpec:
    joint: str
    length: float
    mass: float
    com: float | None = None
    inertia: float | None = None
    payload: float = 0.0


@dataclass(frozen=True)
class ArmSpec:
    gravity: float
    links: tuple


@dataclass(frozen=True)
class BridgeSpec:
    joint_commands_topic: str = "/robot_joint_commands"
    joint_states_topic: str = "/robot_joint_states"
    command_timeout: float = 0.5
    sync_timeout: float = 1.0


@dataclass(frozen=True)
class Robot:
    name: str
    description: str
    joints: tuple
    bridge: BridgeSpec
    arm: ArmSpec | None
    model: dict
    driver: dict
    source: str

    def joint(self, name):
        return next(j for j in self.joints if j.name == name)

    @property
    def motors(self):
        return [j.motor for j in self.joints]

    def motor_parameters(self, joint: JointSpec):
        """(twm_model, twm_driver) start parameters of the joint's motor: the robot's, the joint's, and what
        the joint needs (the encoder at the joint's resolution)."""
        driver = {**self.driver, **joint.driver, "encoder": True,
                  "speed_loop.encoder_counts_per_rev": joint.encoder_counts_per_rev}
        return {**self.model, **joint.model}, driver


def load(path) -> Robot:
    """Read and check a robot file."""
    path = pathlib.Path(path)
    try:
        data = yaml.safe_load(path.read_text())
    except OSError as exc:
        raise RobotError(f"{path}: {exc.strerror}") from None
    except yaml.YAMLError as exc:
        raise RobotError(f"{path}: not YAML: {exc}") from None
    return parse(data, str(path))


def parse(data, source="<robot>") -> Robot:
    """Check a loaded robot document (module docstring)."""
    top = _mapping(source, data)
    _known(source, top, TOP_KEYS)
    if top.get("schema") != SCHEMA:
        _err(f"{source}.schema", f"must be {SCHEMA!r}, got {top.get('schema')!r}")
    name = top.get("name")
    if not isinstance(name, str) or not name or any(c in name for c in "/\\ "):
        _err(f"{source}.name", f"must be a non-empty word, got {name!r}")
    raw_joints = _mapping(f"{source}.joints", top.get("joints"))
    if not raw_joints:
        _err(f"{source}.joints", "must name at least one joint")
    joints = tuple(_joint(f"{source}.joints.{k}", k, v) for k, v in raw_joints.items())
    motors = [j.motor for j in joints]
    for j in joints:
        if motors.count(j.motor) > 1:
            _err(f"{source}.joints.{j.name}.motor", f"motor {j.motor!r} drives more than one joint")
    bridge = _mapping(f"{source}.bridge", top.get("bridge") or {})
    _known(f"{source}.bridge", bridge, BRIDGE_KEYS)
    b = BridgeSpec(**{k: _topic(f"{source}.bridge.{k}", v) if k.endswith("topic")
                      else _number(f"{source}.bridge.{k}", v, minimum=0.0) for k, v in bridge.items()})
    if b.joint_commands_topic == b.joint_states_topic:
        _err(f"{source}.bridge", "the command and state topics must differ")
    arm = _arm(f"{source}.arm", top["arm"], [j.name for j in joints]) if top.get("arm") is not None else None
    return Robot(name, str(top.get("description") or ""), joints, b, arm, _params(f"{source}.model", top.get("model")),
                 _params(f"{source}.driver", top.get("driver")), source)


def _joint(where, name, raw) -> JointSpec:
    if not isinstance(name, str) or not name or any(c in name for c in "/ "):
        _err(where, "a joint's name must be a word")
    j = _mapping(where, raw)
    _known(where, j, JOINT_KEYS)
    for key in ("command_interface", "gear_ratio", "position_limits", "velocity_limit"):
        if key not in j:
            _err(f"{where}.{key}", "is required")
    motor = j.get("motor", name)
    if not isinstance(motor, str) or not motor or any(c in motor for c in "/ "):
        _err(f"{where}.motor", f"must be a word (the namespace /twm/<motor>), got {motor!r}")
    direction = j.get("direction", 1)
    if direction not in (1, -1) or isinstance(direction, bool):
        _err(f"{where}.direction", f"must be 1 or -1, got {direction!r}")
    limits = j["position_limits"]
    if not (isinstance(limits, list) and len(limits) == 2):
        _err(f"{where}.position_limits", f"must be [lower, upper] in rad, got {limits!r}")
    lo, hi = (_number(f"{where}.position_limits", v) for v in limits)
    if not lo < hi:
        _err(f"{where}.position_limits", f"lower must be below upper, got {limits!r}")
    offset = _number(f"{where}.offset", j.get("offset", 0.0))
    if not lo <= offset <= hi:
        _err(f"{where}.offset", f"the pose at start ({offset:g} rad) must be within the position limits")
    counts = j.get("encoder_counts_per_rev", 16384)
    if isinstance(counts, bool) or not isinstance(counts, int) or counts < 4:
        _err(f"{where}.encoder_counts_per_rev", f"must be an integer >= 4, got {counts!r}")
    loop = _mapping(f"{where}.position_loop", j.get("position_loop") or {})
    _known(f"{where}.position_loop", loop, ("kp", "ki", "tolerance"))
    status = _mapping(f"{where}.status", j.get("status") or {})
    _known(f"{where}.status", status, ("speed_tolerance", "relative_tolerance", "persistence"))
    return JointSpec(
        name=name, motor=motor,
        command_interface=_choice(f"{where}.command_interface", j["command_interface"], INTERFACES),
        gear_ratio=_number(f"{where}.gear_ratio", j["gear_ratio"], positive=True), direction=direction,
        offset=offset, position_limits=(lo, hi),
        velocity_limit=_number(f"{where}.velocity_limit", j["velocity_limit"], positive=True),
        encoder_counts_per_rev=counts,
        speed_mode=_choice(f"{where}.speed_mode", j.get("speed_mode", "via_frequency"), SPEED_MODES),
        velocity_filter=_number(f"{where}.velocity_filter", j.get("velocity_filter", 0.02), minimum=0.0),
        position_loop=PositionLoop(**{k: _number(f"{where}.position_loop.{k}", v, minimum=0.0) for k, v in loop.items()}),
        status=StatusLimits(**{k: _number(f"{where}.status.{k}", v, minimum=0.0) for k, v in status.items()}),
        model=_params(f"{where}.model", j.get("model")), driver=_params(f"{where}.driver", j.get("driver")))


def _arm(where, raw, joints) -> ArmSpec:
    arm = _mapping(where, raw)
    _known(where, arm, ("gravity", "links"))
    links = arm.get("links")
    if not isinstance(links, list) or [lk.get("joint") if isinstance(lk, dict) else None for lk in links] != joints:
        _err(f"{where}.links", f"must be one link per joint, in the joints' order {joints}")
    out = []
    for i, raw_link in enumerate(links):
        w = f"{where}.links[{i}]"
        _known(w, raw_link, LINK_KEYS)
        values = {k: _number(f"{w}.{k}", v, minimum=0.0) for k, v in raw_link.items() if k != "joint"}
        if "length" not in values or "mass" not in values:
            _err(w, "needs length [m] and mass [kg]")
        out.append(LinkSpec(joint=raw_link["joint"], **values))
    return ArmSpec(_number(f"{where}.gravity", arm.get("gravity", 9.81), minimum=0.0), tuple(out))


# ---- checks ---------------------------------------------------------------------------------------------
def _err(where, text):
    raise RobotError(f"{where}: {text}")


def _known(where, mapping, allowed):
    for key in mapping:
        if key not in allowed:
            hint = difflib.get_close_matches(str(key), allowed, n=1)
            _err(where, f"unknown key {key!r}" + (f" (did you mean {hint[0]!r}?)" if hint else
                                                   f"; allowed: {', '.join(allowed)}"))


def _mapping(where, value):
    if not isinstance(value, dict):
        _err(where, f"must be a mapping, got {type(value).__name__}")
    return value


def _number(where, value, *, minimum=None, positive=False):
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        _err(where, f"must be a finite number, got {value!r}")
    if minimum is not None and value < minimum:
        _err(where, f"must be >= {minimum:g}, got {value!r}")
    if positive and value <= 0:
        _err(where, f"must be > 0, got {value!r}")
    return float(value)


def _choice(where, value, choices):
    if value not in choices:
        _err(where, f"must be one of {', '.join(choices)}, got {value!r}")
    return value


def _topic(where, value):
    if not isinstance(value, str) or not value.startswith("/") or " " in value:
        _err(where, f"must be an absolute topic name, got {value!r}")
    return value


def _params(where, value):
    value = _mapping(where, value or {})
    for k, v in value.items():
        if not isinstance(v, (bool, int, float, str, list)):
            _err(f"{where}.{k}", f"a parameter value must be a bool, number, string or list, got {v!r}")
    return dict(value)
