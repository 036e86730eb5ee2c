"""The arm's inverse dynamics (twm_joint.core.arm) against closed forms: a static arm's gravity torques, the
mass matrix (symmetric, positive, the two-link formulas) and the power balance of the velocity terms."""

import math

import numpy as np
import pytest

from twm_joint.core.arm import Link, PlanarArm

G = 9.81
ARM = PlanarArm([Link.rod(0.3, 0.5), Link.rod(0.25, 0.25, payload=0.1)], G)


def mass_matrix(arm, q):
    n = len(q)
    return np.array([[arm.torques(q, [0.0] * n, np.eye(n)[j], gravity=False)[i] for j in range(n)] for i in range(n)])


def test_gravity_of_a_static_arm_is_the_weights_times_their_lever_arms():
    q = [0.4, -0.9]
    tau = ARM.torques(q, [0, 0], [0, 0])
    c1, c12 = math.cos(q[0]), math.cos(q[0] + q[1])
    tip = 0.25  # the payload at the end of the second link
    elbow = 0.25 * G * 0.125 * c12 + 0.1 * G * tip * c12
    shoulder = 0.5 * G * 0.15 * c1 + (0.25 + 0.1) * G * 0.3 * c1 + elbow
    assert tau == pytest.approx([shoulder, elbow], rel=1e-12)
    assert ARM.torques([math.pi / 2, 0.0], [0, 0], [0, 0]) == pytest.approx([0.0, 0.0], abs=1e-12)  # upright


def test_mass_matrix_is_the_two_link_closed_form():
    l1, m1 = 0.3, 0.5
    link2 = Link.rod(0.25, 0.25, payload=0.1)
    m2, c2, i2 = link2.mass, link2.com, link2.inertia
    i1 = m1 * l1**2 / 12
    for q2 in (0.0, 1.0, -2.5):
        m = mass_matrix(ARM, [0.3, q2])
        m22 = i2 + m2 * c2**2
        m12 = m22 + m2 * l1 * c2 * math.cos(q2)
        m11 = i1 + m1 * (l1 / 2) ** 2 + m2 * l1**2 + 2 * m12 - m22
        np.testing.assert_allclose(m, [[m11, m12], [m12, m22]], rtol=1e-12)
        assert np.all(np.linalg.eigvalsh(m) > 0)


def test_the_velocity_terms_do_no_work_beyond_the_change_of_kinetic_energy():
    q, qd, qdd = np.array([0.3, -0.5]), np.array([0.7, -0.4]), np.array([0.2, 0.9])

    def kinetic(q, qd):
        return 0.5 * qd @ mass_matrix(ARM, q) @ qd

    h = 1e-6
    ahead = kinetic(q + h * qd + 0.5 * h * h * qdd, qd + h * qdd)
    behind = kinetic(q - h * qd + 0.5 * h * h * qdd, qd - h * qdd)
    dke = (ahead - behind) / (2 * h)
    assert qd @ np.array(ARM.torques(q, qd, qdd, gravity=False)) == pytest.approx(dke, rel=1e-6)


def test_loads_split_each_joint_into_its_own_inertia_and_the_rest():
    q, qd, qdd = [0.2, 0.8], [0.5, -0.3], [1.5, -2.0]
    m = mass_matrix(ARM, q)
    tau = ARM.torques(q, qd, qdd)
    for k, (inertia, rest) in enumerate(ARM.loads(q, qd, qdd)):
        assert inertia == pytest.approx(m[k, k], rel=1e-12)
        assert inertia * qdd[k] + rest == pytest.approx(tau[k], rel=1e-12)


def test_a_payload_is_folded_into_its_link():
    bare, loaded = Link.rod(0.4, 1.0), Link.rod(0.4, 1.0, payload=0.5)
    assert loaded.mass == 1.5 and loaded.com == pytest.approx((0.2 + 0.5 * 0.4) / 1.5)
    about_joint = lambda link: link.inertia + link.mass * link.com**2  # noqa: E731
    assert about_joint(loaded) == pytest.approx(about_joint(bare) + 0.5 * 0.4**2)
