"""The joint bridge's logic, without ROS: a robot's joints between a ros2_control-style controller and the
emulated motors and drivers.

Per tick (the motors' publish period) :meth:`Bridge.sense` takes each joint's :class:`~.joint.DriveSample`
and returns the joints' states as the encoders report them (for the controller's ``joint_states_topic``) and
their ground truth; then, once the controller has answered, :meth:`Bridge.answer` returns the DriverCommand
fields of each motor, the arm's load on each motor (:mod:`.arm`), each joint's status and the diagnostics
due. Commands from the controller (``sensor_msgs/JointState`` on ``joint_commands_topic``: joint names with
positions and/or velocities, as ``joint_state_topic_hardware_interface/JointStateTopicSystem`` sends them)
go to :meth:`Bridge.command`: a command naming an unknown joint, lacking a joint's interface, with a NaN or
beyond a limit is refused whole (the reason returned, the previous command stays in force).

The arm's load on joint k (``arm`` in the robot file) enters its motor as an inertia M_kk(q) / N^2 and a torque
direction x (the rest of tau_k) / N [N m at the motor], computed from the motors' true angles and speeds at the
tick and the other joints' accelerations over the last period.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from .arm import PlanarArm
from .joint import OK, WARN, Joint

#: /diagnostics at least this often [s of tick time] besides every change.
DIAGNOSTICS_PERIOD = 1.0


@dataclass
class Sensed:
    """What the joints report at a tick, per joint in the robot's order: ``states`` as the encoders and the
    model's shaft torque give them (the controller's), ``truth`` from the model's ground truth; each
    (position [rad], velocity [rad/s], effort [N m])."""

    t: float
    states: list
    truth: list


@dataclass
class Answer:
    """The answer to a tick: per motor ``commands`` (DriverCommand fields) and ``loads`` ((torque [N m],
    inertia [kg m^2]) at the motor; empty without an arm); per joint ``statuses`` and ``targets`` (position
    target [rad] or NaN, the speed asked of the driver [rad/s]); ``diagnostics``: the (level, name, message,
    values) records due."""

    commands: dict
    loads: dict
    statuses: list
    targets: list
    diagnostics: list = field(default_factory=list)


class Bridge:
    """The joints of ``robot`` (a :class:`~.robot.Robot`), updated at each tick of the motors."""

    def __init__(self, robot):
        self.robot = robot
        self.joints = [Joint(spec) for spec in robot.joints]
        self.by_name = {j.spec.name: j for j in self.joints}
        self.arm = PlanarArm.of(robot.arm) if robot.arm is not None else None
        self.enabled = True
        self.last_command_t = None  # [s]
        self.timed_out = False
        self.counts = {"commands": 0, "refused": 0}
        self.last_refusal = ""
        self._events = []  # diagnostics due at the next tick
        self._last_status = {}
        self._next_diagnostics = None
        self._true_speed = None  # the joints' true speeds at the last tick (for the arm's accelerations)
        self._samples, self._sensed = None, None

    # ---- inputs -----------------------------------------------------------------------------------------
    def command(self, t, names, positions, velocities):
        """A controller's command at ``t`` [s]: joint ``names`` with ``positions`` and ``velocities`` (each
        empty or one per name). Returns None when taken, else the reason it was refused."""
        reason = self._check(names, positions, velocities)
        if reason is not None:
            self.counts["refused"] += 1
            self.last_refusal = reason
            self._events.append((WARN, "twm_joint: commands", f"refused: {reason}",
                                 {"refused": str(self.counts["refused"])}))
            return reason
        for i, name in enumerate(names):
            self.by_name[name].accept(t, positions[i] if positions else None, velocities[i] if velocities else None)
        self.counts["commands"] += 1
        self.last_command_t = t
        if self.timed_out:
            self.timed_out = False
            self._events.append((OK, "twm_joint: commands", "commands again: drives on", {}))
        return None

    def _check(self, names, positions, velocities):
        if not names:
            return "no joint names"
        if len(set(names)) != len(names):
            return "a joint is named twice"
        for what, values in (("positions", positions), ("velocities", velocities)):
            if values and len(values) != len(names):
                return f"{len(values)} {what} for {len(names)} joint names"
        for i, name in enumerate(names):
            joint = self.by_name.get(name)
            if joint is None:
                return f"{name!r} is not a joint of {self.robot.name} (its joints: {', '.join(self.by_name)})"
            reason = joint.check(positions[i] if positions else None, velocities[i] if velocities else None)
            if reason is not None:
                return reason
        return None

    def set_enabled(self, enabled):
        """Drives on or off (off: the DriverCommands disable the outputs; the motors hold by friction)."""
        if bool(enabled) != self.enabled:
            self.enabled = bool(enabled)
            self._events.append((OK, "twm_joint: drives", "drives on" if enabled else "drives off", {}))

    # ---- one tick: sense, then (after the controller's command) answer --------------------------------------
    def sense(self, t, samples):
        """The joints at tick ``t`` [s] from ``samples`` (one :class:`~.joint.DriveSample` per joint, in order)."""
        dt = 0.0 if self._sensed is None else t - self._sensed.t
        self._samples = list(samples)
        self._sensed = Sensed(t, [], [])
        for joint, sample in zip(self.joints, self._samples, strict=True):
            self._sensed.states.append(joint.measure(sample, dt))
            self._sensed.truth.append(joint.truth(sample))
        return self._sensed

    def answer(self):
        """The :class:`Answer` to the tick last sensed, with the commands taken meanwhile."""
        sensed = self._sensed
        t = sensed.t
        timeout = self.robot.bridge.command_timeout
        if (timeout > 0 and self.last_command_t is not None and not self.timed_out
                and t - self.last_command_t > timeout + 1e-9):
            self.timed_out = True
            self._events.append((WARN, "twm_joint: commands", f"no command for {timeout:g} s: drives off", {}))
        on = self.enabled and not self.timed_out
        out = Answer({}, {}, [], [])
        for joint, sample, (position, _, _) in zip(self.joints, self._samples, sensed.states, strict=True):
            out.commands[joint.spec.motor] = joint.driver_command(joint.control(position) if on else 0.0, on)
            out.statuses.append(joint.status(sample, on))
            out.targets.append((joint.target if joint.target is not None else math.nan, joint.setpoint))
        if self.arm is not None:
            out.loads = self._loads(sensed.truth)
        out.diagnostics = self._diagnostics(t, out.statuses)
        return out

    def _loads(self, truth):
        q = [p for p, _, _ in truth]
        qd = [v for _, v, _ in truth]
        dt = self.joints[0].dt
        previous = self._true_speed if self._true_speed is not None and dt > 0.0 else qd
        qdd = [(v - v0) / dt if dt > 0.0 else 0.0 for v, v0 in zip(qd, previous, strict=True)]
        self._true_speed = qd
        loads = {}
        for joint, (inertia, rest) in zip(self.joints, self.arm.loads(q, qd, qdd), strict=True):
            n = joint.spec.gear_ratio
            loads[joint.spec.motor] = (joint.spec.direction * rest / n, inertia / (n * n))
        return loads

    def _diagnostics(self, t, statuses):
        due = self._next_diagnostics is None or t >= self._next_diagnostics - 1e-9
        records, self._events = self._events, []
        for joint, status in zip(self.joints, statuses, strict=True):
            name = joint.spec.name
            changed = self._last_status.get(name) != (status.state, status.level)
            if changed or due:
                self._last_status[name] = (status.state, status.level)
                values = {"state": status.state, **{k: _text(v) for k, v in status.values.items()}}
                records.append((status.level, f"twm_joint: {name}", status.message, values))
        if due:
            self._next_diagnostics = t + DIAGNOSTICS_PERIOD
            level = WARN if self.timed_out else OK
            records.append((level, "twm_joint: commands", "no command: drives off" if self.timed_out else
                            "drives on" if self.enabled else "drives off",
                            {"commands": str(self.counts["commands"]), "refused": str(self.counts["refused"]),
                             "last_refusal": self.last_refusal}))
        return records


def _text(value):
    return f"{value:.6g}" if isinstance(value, float) else str(value)
