"""Contact laws (thesis 2.1.2, 2.2.3) on hand-checkable trajectories."""

import numpy as np
import pytest

from twm_model.physics.contact.interface import Interface, Kinematics, march, periodic_derivative, simpson_weights


def _kinematics(time_fn, n_steps, omega, overlap=(0, 0.0), rate=(0, 0.0), delta=(0, 0.0)):
    """One point, one unknown (x = 1): each quantity is coefficient × time_fn[index]."""
    fn = np.array([[overlap[0]], [rate[0]], [delta[0]]])
    coef = np.array([overlap[1], rate[1], delta[1]], float).reshape(3, 1, 1)
    phase = 2 * np.pi * np.arange(n_steps, 2 * n_steps) / n_steps
    proj = np.vstack([np.ones(n_steps), np.exp(-1j * phase)]) / n_steps
    return Kinematics(time_fn, fn, coef, proj, 2 * np.pi / (omega * n_steps))


def _single_point(overlap, delta, n_steps, omega):
    """Constant overlap [m] and δ = delta·cos(ωt) [m]."""
    phase = 2 * np.pi * np.arange(2 * n_steps) / n_steps
    time_fn = np.vstack([np.ones(2 * n_steps), np.cos(phase)])
    return _kinematics(time_fn, n_steps, omega, overlap=(0, overlap), delta=(1, delta))


@pytest.mark.parametrize("amplitude_ratio", [1.5, 3.0, 10.0])
def test_jenkins_loop_area(amplitude_ratio):
    """With a negligible damper the shear element is a Jenkins element (spring + Coulomb slider): the
    energy per cycle is the loop area 4 f_max (X - f_max/k), dissipated by the slider (5.36)."""
    omega, k_n, k_t, mu = 2 * np.pi * 40e3, 6e12, 1.5e12, 0.14
    overlap = 5e-8
    f_max = mu * k_n * overlap
    amp = amplitude_ratio * f_max / k_t
    iface = Interface(k_n=k_n, c_n=0.0, k_t=k_t, c_t=1e-9 * k_t / omega, mu=mu)
    pts = march(_single_point(overlap, amp, 4000, omega), np.array([1.0]), iface)
    energy = pts.friction_power[0] * 2 * np.pi / omega
    expected = 4 * f_max * (amp - f_max / k_t)
    assert energy == pytest.approx(expected, rel=2e-3)
    # after each reversal it sticks until δ has moved back by 2 f_max / k
    assert pts.stick[0] == pytest.approx(np.arccos(1 - 2 / amplitude_ratio) / np.pi, abs=2e-3)


def test_no_slip_below_friction_limit():
    """Small shear oscillations stick throughout and dissipate only in the damper: <v̇ f> = ½ c ω² X²."""
    omega, k_n, k_t, mu = 2 * np.pi * 40e3, 6e12, 1.5e12, 0.14
    overlap = 5e-8
    amp = 0.2 * mu * k_n * overlap / k_t
    c_t = 0.13 * k_t / omega
    pts = march(_single_point(overlap, amp, 2000, omega), np.array([1.0]),
                Interface(k_n=k_n, c_n=0.0, k_t=k_t, c_t=c_t, mu=mu))
    assert pts.stick[0] == pytest.approx(1.0)
    assert pts.friction_power[0] == 0.0
    shear = np.mean(periodic_derivative(pts.v_c, omega) * pts.f_v)  # (5.35), as ideal_wave.evaluate takes it
    assert shear == pytest.approx(0.5 * c_t * omega**2 * amp**2, rel=5e-3)


def test_no_tension():
    """The normal pressure is never negative and vanishes out of contact (2.42)-(2.43)."""
    omega, n_steps = 2 * np.pi * 40e3, 500
    phase = 2 * np.pi * np.arange(2 * n_steps) / n_steps
    time_fn = np.vstack([np.cos(phase) - 0.5, -omega * np.sin(phase)])
    kin = _kinematics(time_fn, n_steps, omega, overlap=(0, 1e-7), rate=(1, 1e-7))  # Δw = 1e-7 cos φ - 5e-8
    pts = march(kin, np.array([1.0]), Interface(k_n=6e12, c_n=2.4e6, k_t=1.5e12, c_t=7e5, mu=0.14))
    overlap = 1e-7 * np.cos(phase[n_steps:]) - 5e-8
    assert np.all(pts.f_w >= 0.0)
    assert np.all(pts.f_w[0, overlap <= 0] == 0.0)
    # the damper releases the contact before the overlap closes (force leads displacement, Figure 5.5)
    leaving = (overlap > 0) & (np.sin(phase[n_steps:]) > 0) & (pts.f_w[0] == 0.0)
    assert leaving.any()


def test_interface_constants_eq_2_8():
    iface = Interface.from_polymer(0.7e9 + 0.07e9j, 0.26e9 + 0.033e9j, 0.33, 0.178e-3, 2 * np.pi * 40e3, 0.14)
    alpha = (1 - 0.33) / ((1 - 0.66) * 1.33)
    assert alpha == pytest.approx(1.48, abs=0.01)  # "α ≈ 1.5 for ν ≈ 0.33" (2.1.2)
    assert iface.k_n == pytest.approx(alpha * 0.7e9 / 0.178e-3)
    assert iface.c_t == pytest.approx(0.033e9 / (2 * np.pi * 40e3 * 0.178e-3))


def test_simpson_weights_integrate_cubics_exactly():
    x = np.linspace(0, 1, 7)
    assert simpson_weights(7) @ (x**3 - 2 * x) == pytest.approx(0.25 - 1.0)
    with pytest.raises(ValueError):
        simpson_weights(6)
