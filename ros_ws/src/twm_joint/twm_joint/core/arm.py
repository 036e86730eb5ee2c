"""The robot's load on its joints: a serial chain of rigid links in a vertical plane.

Joint k turns link k about an axis normal to the plane; ``q[k]`` [rad] is link k's angle to link k-1 (link 0's
to the horizontal +x axis), positive toward +y (up), so the absolute angle of link k is ``q[0] + ... + q[k]``.
Gravity acts along -y. Inverse dynamics by the recursive Newton-Euler algorithm (in the plane):

    tau = M(q) q'' + c(q, q') + g(q)

``tau[k]`` [N m at the joint] is the torque joint k must exert on link k for the motion. Seen from a motor
geared to the joint, the joint's own term M_kk q''_k is an inertia and the rest a torque (:meth:`PlanarArm.loads`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass


@dataclass(frozen=True)
class Link:
    """One rigid link: ``length`` [m] from its joint to the next, ``mass`` [kg], its centre of mass ``com`` [m]
    from its joint along the link, ``inertia`` [kg m^2] about the centre of mass, normal to the plane."""

    length: float
    mass: float
    com: float
    inertia: float

    @classmethod
    def rod(cls, length, mass, com=None, inertia=None, payload=0.0):
        """A link with defaults of a uniform rod (``com`` = length / 2, ``inertia`` = m l^2 / 12) and a point
        mass ``payload`` [kg] at its end folded in."""
        com = 0.5 * length if com is None else com
        inertia = mass * length**2 / 12.0 if inertia is None else inertia
        total = mass + payload
        if payload == 0.0 or total == 0.0:
            return cls(length, mass, com, inertia)
        c = (mass * com + payload * length) / total
        return cls(length, total, c, inertia + mass * (com - c) ** 2 + payload * (length - c) ** 2)


class PlanarArm:
    """The chain of ``links`` (from the base) under ``gravity`` [m/s^2] (module docstring)."""

    def __init__(self, links, gravity=9.81):
        self.links = tuple(links)
        self.gravity = float(gravity)

    @classmethod
    def of(cls, spec):
        """The arm of a robot file's ``arm:`` (:class:`~.robot.ArmSpec`)."""
        return cls([Link.rod(lk.length, lk.mass, lk.com, lk.inertia, lk.payload) for lk in spec.links], spec.gravity)

    def torques(self, q, qd, qdd, gravity=True):
        """Joint torques [N m] for angles ``q`` [rad], speeds ``qd`` [rad/s] and accelerations ``qdd``
        [rad/s^2] (sequences, one per link); without gravity if ``gravity`` is false."""
        n = len(self.links)
        # forward: the links' angular speed w, acceleration a and the linear acceleration of each joint;
        # gravity as an upward acceleration of the base
        phi = w = a = 0.0
        acc = (0.0, self.gravity if gravity else 0.0)
        frames = []
        for k, link in enumerate(self.links):
            phi += q[k]
            w += qd[k]
            a += qdd[k]
            u = (math.cos(phi), math.sin(phi))
            centre = _point_acceleration(acc, u, link.com, w, a)
            frames.append((u, centre, a))
            acc = _point_acceleration(acc, u, link.length, w, a)
        # backward: force f on link k from link k-1, moment about joint k
        f = (0.0, 0.0)
        moment = 0.0
        tau = [0.0] * n
        for k in range(n - 1, -1, -1):
            link = self.links[k]
            u, centre, a = frames[k]
            inertial = (link.mass * centre[0], link.mass * centre[1])
            moment = (link.inertia * a + _cross(link.com, u, inertial) + _cross(link.length, u, f) + moment)
            f = (inertial[0] + f[0], inertial[1] + f[1])
            tau[k] = moment
        return tau

    def loads(self, q, qd, qdd):
        """Per joint k: (M_kk(q) [kg m^2], the rest of tau_k [N m]) with the other joints' accelerations
        ``qdd`` and its own taken as 0: what the joint's actuator carries besides accelerating M_kk."""
        n = len(self.links)
        zero = [0.0] * n
        out = []
        for k in range(n):
            unit = [1.0 if j == k else 0.0 for j in range(n)]
            own = self.torques(q, zero, unit, gravity=False)[k]
            others = [0.0 if j == k else qdd[j] for j in range(n)]
            out.append((own, self.torques(q, qd, others)[k]))
        return out


def _point_acceleration(base, u, r, w, a):
    """Acceleration of the point r u from a point accelerating ``base`` on a body turning at w, w'=a."""
    return (base[0] - a * r * u[1] - w * w * r * u[0], base[1] + a * r * u[0] - w * w * r * u[1])


def _cross(r, u, force):
    """z component of (r u) x force."""
    return r * (u[0] * force[1] - u[1] * force[0])
