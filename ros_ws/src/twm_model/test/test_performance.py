"""Power bookkeeping (thesis 2.1.1, 2.2.6) against time-domain integrals."""

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from twm_model.physics.steady_state import performance


def test_complex_stiffness_oscillator_matches_equivalent_viscous_time_solution():
    """m ẍ + k(1+iβ) x = F e^{iωt} (2.6) equals the viscous system with c_eq = kβ/ω (2.4) at steady state:
    same amplitude and phase, and the dissipated power ½ ω Im(λ)|X|² (5.24) equals ⟨c_eq ẋ²⟩."""
    m, k, beta, force = 0.05, 3.0e9, 1.0 / 900, 2.0
    omega = 1.01 * np.sqrt(k / m)
    lam = k * (1 + 1j * beta) / m
    x = (force / m) / (lam - omega**2)  # per unit mass, as the mass-normalised modes of (2.58)
    c_eq = k * beta / omega
    period = 2 * np.pi / omega

    def rhs(t, y):
        return [y[1], (force * np.cos(omega * t) - c_eq * y[1] - k * y[0]) / m]

    n_periods = 4000  # ≫ the decay time 2m/c_eq in periods
    sol = solve_ivp(rhs, (0, n_periods * period), [0.0, 0.0], method="DOP853", rtol=1e-10, atol=1e-16,
                    dense_output=True)
    t = np.linspace((n_periods - 1) * period, n_periods * period, 2001)[:-1]
    disp, vel = sol.sol(t)
    coeff = 2 * np.mean(disp * np.exp(-1j * omega * t))
    assert coeff == pytest.approx(x, rel=1e-3)
    loss = performance.vibration_power(omega, lam, np.sqrt(m) * x)  # modal coordinate z = √m x
    assert loss == pytest.approx(np.mean(c_eq * vel**2), rel=2e-3)
    assert loss == pytest.approx(np.pi * k * beta * abs(x) ** 2 / period, rel=1e-9)  # (2.3) per cycle


def test_parseval_power_matches_time_average():
    """½ Re Σ Vᴴ I (2.72) equals the time average of v(t)ᵀ i(t) for multi-harmonic two-phase signals."""
    rng = np.random.default_rng(1)
    orders = (1, 3, 5)
    v = rng.normal(size=(3, 2)) + 1j * rng.normal(size=(3, 2))
    i = rng.normal(size=(3, 2)) + 1j * rng.normal(size=(3, 2))
    phase = 2 * np.pi * np.arange(4096) / 4096
    basis = np.exp(1j * np.outer(orders, phase))
    vt = np.real(np.einsum("ha,hk->ak", v, basis))
    it = np.real(np.einsum("ha,hk->ak", i, basis))
    assert performance.parseval_power(v, i) == pytest.approx(np.mean(np.sum(vt * it, axis=0)), rel=1e-12)


def test_dielectric_loss_is_positive_for_lossy_permittivity():
    """ε = ε'(1 - i tanδ) (2.7) dissipates ½ ω |V|² C' tanδ (5.21)."""
    c = 9e-9 * (1 - 0.021j)
    v = np.array([150.0, 150.0j])
    omega = 2 * np.pi * 40e3
    expected = 0.5 * omega * 9e-9 * 0.021 * np.sum(np.abs(v) ** 2)
    assert performance.dielectric_power(omega, v, np.array([c, c])) == pytest.approx(expected)
    i = performance.currents(omega, v, np.zeros((2, 2)), np.array([c, c]), np.zeros(2))
    assert performance.parseval_power(v, i[0]) == pytest.approx(expected)
