"""Fixtures of the twm_model tests.

``synthetic_motor``: a small hand-made motor satisfying the physics-core contract (docs/DESIGN.md), for
unit tests of the contact and solver code independent of the Rayleigh-Ritz model. Magnitudes resemble the
USR60.
"""

from types import SimpleNamespace

import numpy as np
import pytest

from twm_model.physics.contact.interface import Interface


def make_motor(two_sided=False, q_p=120.0):
    lam_s = (2 * np.pi * 39.96e3) ** 2 * (1 + 1j / 900)
    lam_r = (2 * np.pi * 52.89e3) ** 2 * (1 + 1j / 300)
    theta0 = 2.0 * (1 - 1j / q_p)  # modal coupling [N/V kg^-1/2]
    stator = SimpleNamespace(
        lam=np.array([lam_s, lam_s]),
        # array A drives mode c, array B mode s: V_B = i V_A (phase_b = +π/2) gives the backward wave
        # Z ∝ (1, +i), which turns the rotor toward +θ (positive speed), as DESIGN.md requires.
        theta=theta0 * np.eye(2),
        cp=np.array([9e-9 * (1 - 0.021j)] * 2),
        theta_sensor=0.1 * theta0 * np.array([1.0, 0.3]),
        c_sensor=1e-9 * (1 - 0.021j),
        surface=lambda r: (7.0 * (r - 0.02) / 0.01, 9 * 0.003 / r * 7.0 * (r - 0.02) / 0.01),
    )
    rotor = SimpleNamespace(
        lam=np.array([lam_r, lam_r]),
        surface=lambda r: (10.0 * np.ones_like(r), -9 * 0.002 / r * 10.0 * np.ones_like(r)),
    )
    def springs(omega):
        iface = Interface.from_polymer(0.7e9 + 0.07e9j, 0.26e9 + 0.033e9j, 0.346, 0.178e-3, omega, 0.14)
        return iface.k_n, iface.c_n, iface.k_t, iface.c_t

    contact = SimpleNamespace(r_in=0.0265, r_out=0.0295, preload=160.0, mu=0.14, springs=springs)
    return _Motor(n_waves=9, stator=stator, rotor=rotor, contact=contact, two_sided=two_sided)


class _Motor(SimpleNamespace):
    """A namespace that, like the real Motor, can be weakly referenced (the solvers cache per motor)."""


@pytest.fixture
def synthetic_motor():
    """Factory ``make_motor(two_sided=False, q_p=120.0)`` of the hand-made motor."""
    return make_motor
