"""One robot joint on one emulated motor: gear, direction, offset and encoder; limits; the position loop; status.

Angles and speeds here are at the joint [rad, rad/s] unless named ``motor_*`` (at the motor shaft); torques
at the joint [N m] unless named ``motor_*``. The joint angle is q = direction θ / gear_ratio + offset for the
motor angle θ; a torque τ at the motor is direction gear_ratio τ at the joint (an ideal gear).

What the joint reports comes from its encoder (counts of the motor shaft, floored as an incremental encoder
counts) and the model's shaft torque; nothing here knows what the motor can do: holding, slipping, the dead
zone at low speed, derating and the speed it cannot reach are read from what the motor and driver do.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

#: A position command more than this long after the previous one gives no feedforward speed [s].
FEEDFORWARD_GAP = 0.1
#: Encoder moving on this many ticks in a row with the drive's output off: the joint slips.
SLIP_TICKS = 3
OK, WARN, ERROR = 0, 1, 2


@dataclass
class DriveSample:
    """What the joint's motor and driver showed at a tick: ``motor_position`` [rad] (the encoder's shaft),
    ``motor_effort`` [N m] (the model's shaft torque), the ground truth ``true_position`` [rad],
    ``true_speed`` [rad/s] and ``true_load`` [N m] (MotorState), and the driver's ``state`` (its state name),
    ``output`` (its largest phase amplitude [V]) and ``faults`` (names)."""

    motor_position: float
    motor_effort: float
    true_position: float
    true_speed: float
    true_load: float
    state: str = "disabled"
    output: float = 0.0
    faults: tuple = ()


@dataclass
class JointStatus:
    """What a controller can read about a joint: ``state`` (tracking, starting, holding, slipping, saturated,
    dead_zone, at_limit, derated, fault, off), a level (OK, WARN, ERROR), a message and key values.

    ``saturated``/``dead_zone``: driven, the encoder speed has been below/above the speed asked by more than
    the tolerance for the persistence (the motor cannot do it: the load, the start-up, the lowest speed it
    runs at); ``slipping``: the drive's output off and the encoder moving (the load beyond the holding torque).
    """

    state: str
    level: int
    message: str
    values: dict = field(default_factory=dict)


class Joint:
    """A joint of :class:`~twm_joint.core.robot.JointSpec` ``spec``, updated at ticks ``dt`` [s] apart."""

    def __init__(self, spec):
        self.spec = spec
        self.dt = 0.0  # since the last tick [s]
        self.rad_per_count = 2.0 * math.pi / spec.encoder_counts_per_rev
        self.counts = None  # the encoder's count at the last tick
        self.speed = 0.0  # encoder speed [rad/s], filtered
        self.target = None  # position target [rad] (position joints)
        self.feedforward = 0.0  # [rad/s] (position joints)
        self.velocity = 0.0  # commanded speed [rad/s] (velocity joints)
        self.last_position_command = None  # (t [s], position [rad])
        self.integral = 0.0
        self.holding = True
        self.at_limit = False
        self.setpoint = 0.0  # the speed asked of the driver [rad/s]
        self.direction = 1  # of the last DriverCommand
        self._slow = self._fast = 0.0  # how long the speed has been below / above the setpoint [s]
        self._moving = 0  # ticks the encoder moved in a row
        self._delta = 0  # counts it moved at the last tick

    # ---- conversions ------------------------------------------------------------------------------------
    def angle(self, motor_angle):
        return self.spec.direction * motor_angle / self.spec.gear_ratio + self.spec.offset

    def rate(self, motor_rate):
        return self.spec.direction * motor_rate / self.spec.gear_ratio

    def torque(self, motor_torque):
        return self.spec.direction * self.spec.gear_ratio * motor_torque

    # ---- commands ---------------------------------------------------------------------------------------
    def check(self, position, velocity):
        """Why a command of ``position`` and/or ``velocity`` (None: not given) is refused, or None. The joint's
        interface must be given; any value given must be finite and within the joint's limits."""
        spec = self.spec
        if (position if spec.command_interface == "position" else velocity) is None:
            return f"joint {spec.name!r}: no {spec.command_interface} (its command interface)"
        for what, value in (("position", position), ("velocity", velocity)):
            if value is not None and not math.isfinite(value):
                return f"joint {spec.name!r}: {what} is {value}"
        lo, hi = spec.position_limits
        if position is not None and not lo <= position <= hi:
            return f"joint {spec.name!r}: position {position:.6g} rad outside its limits [{lo:g}, {hi:g}] rad"
        if velocity is not None and abs(velocity) > spec.velocity_limit:
            return f"joint {spec.name!r}: velocity {velocity:.6g} rad/s beyond its limit {spec.velocity_limit:g} rad/s"
        return None

    def accept(self, t, position, velocity):
        """A command at ``t`` [s] that :meth:`check` passed. A position joint takes the position as its target
        and the velocity given, else the speed between its last two position commands, as feedforward."""
        if self.spec.command_interface == "velocity":
            self.velocity = velocity
            return
        if velocity is None:
            velocity = 0.0
            last = self.last_position_command
            if last is not None and 0.0 < t - last[0] <= FEEDFORWARD_GAP:
                velocity = (position - last[1]) / (t - last[0])
        limit = self.spec.velocity_limit
        self.feedforward = min(max(velocity, -limit), limit)
        self.target = position
        self.last_position_command = (t, position)

    # ---- each tick --------------------------------------------------------------------------------------
    def measure(self, sample: DriveSample, dt):
        """(position [rad], velocity [rad/s], effort [N m]) as the joint's encoder and the model's shaft
        torque report them ``dt`` [s] after the last tick; updates the encoder speed."""
        self.dt = dt
        counts = math.floor(sample.motor_position / self.rad_per_count)
        raw = 0.0 if self.counts is None or dt <= 0.0 else self.rate((counts - self.counts) * self.rad_per_count) / dt
        self._delta = 0 if self.counts is None else counts - self.counts
        self._moving = self._moving + 1 if self._delta else 0
        self.counts = counts
        tau = self.spec.velocity_filter
        self.speed += (raw - self.speed) * (dt / (tau + dt) if dt > 0.0 else 0.0)
        return self.angle(counts * self.rad_per_count), self.speed, self.torque(sample.motor_effort)

    def truth(self, sample: DriveSample):
        """(position, velocity, effort = the load's torque) at the joint, from the model's ground truth."""
        return self.angle(sample.true_position), self.rate(sample.true_speed), self.torque(sample.true_load)

    def control(self, position):
        """The speed [rad/s] to ask of the driver's speed loop at the measured ``position`` [rad]."""
        spec = self.spec
        limit = spec.velocity_limit
        if spec.command_interface == "velocity":
            lo, hi = spec.position_limits
            self.at_limit = (position >= hi and self.velocity > 0) or (position <= lo and self.velocity < 0)
            return 0.0 if self.at_limit else self.velocity
        if self.target is None:
            return 0.0
        loop = spec.position_loop
        error = self.target - position
        if abs(error) <= (2.0 if self.holding else 1.0) * loop.tolerance and self.feedforward == 0.0:
            self.holding, self.integral = True, 0.0
            return 0.0
        self.holding = False
        integral = self.integral + loop.ki * error * self.dt
        v = self.feedforward + loop.kp * error + integral
        if abs(v) <= limit:
            self.integral = integral
        return min(max(v, -limit), limit)

    def driver_command(self, speed, enabled):
        """The DriverCommand fields for joint speed ``speed`` [rad/s]. The direction changes only at standstill
        (while the encoder still moves the old way the speed asked is 0); at zero speed it is kept."""
        motor = self.spec.direction * self.spec.gear_ratio * speed
        turn = 0 if motor == 0.0 else (1 if motor > 0 else -1)
        if turn and turn != self.direction and self._delta * self.direction > 0:
            motor = speed = 0.0
        elif turn:
            self.direction = turn
        self.setpoint = speed
        return {"enable": bool(enabled), "direction": self.direction, "speed_setpoint": abs(motor),
                "speed_mode": self.spec.speed_mode}

    def status(self, sample: DriveSample, enabled):
        """The joint's :class:`JointStatus` after this tick's :meth:`measure` and :meth:`control`."""
        limits = self.spec.status
        values = {"setpoint": self.setpoint, "speed": self.speed, "driver": sample.state,
                  "output": sample.output}
        if sample.state in ("fault", "timeout"):
            self._slow = self._fast = 0.0
            faults = ", ".join(sample.faults) or sample.state
            return JointStatus("fault", ERROR, f"driver {sample.state}: {faults}", values)
        if self.at_limit:
            self._slow = self._fast = 0.0
            return JointStatus("at_limit", WARN, "at its position limit: stopped", values)
        if sample.output == 0.0:
            self._slow = self._fast = 0.0
            if self._moving >= SLIP_TICKS:
                return JointStatus("slipping", WARN, "drive off and the joint moving: the load exceeds the holding "
                                   "torque", values)
            return JointStatus("holding" if enabled else "off", OK, "drive off, held by friction", values)
        v, s = self.setpoint, self.speed
        tol = limits.speed_tolerance + limits.relative_tolerance * abs(v)
        slow = v != 0.0 and (s * v < 0.0 or abs(s) < abs(v) - tol)
        fast = v != 0.0 and abs(s) > abs(v) + tol
        self._slow = self._slow + self.dt if slow else 0.0  # while driven, whatever the driver is doing
        self._fast = self._fast + self.dt if fast else 0.0
        if self._slow >= limits.persistence:
            return JointStatus("saturated", WARN, f"cannot reach {v:.4g} rad/s (at {s:.4g} rad/s, driver "
                               f"{sample.state})", values)
        if self._fast >= limits.persistence:
            return JointStatus("dead_zone", WARN, f"cannot run as slowly as {v:.4g} rad/s (at {s:.4g} rad/s)",
                               values)
        if sample.state == "derated":
            return JointStatus("derated", WARN, "the driver derates the motor (over temperature)", values)
        if sample.state != "tracking":
            return JointStatus("starting", OK, f"driver {sample.state}", values)
        return JointStatus("tracking", OK, "tracking", values)
