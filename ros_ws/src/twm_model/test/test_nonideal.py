"""Non-ideal waves (thesis 2.2.5, 5.1.1, 5.1.3) on the hand-made motor of conftest.py."""

import numpy as np
import pytest

from twm_model.physics.contact.nonideal_wave import WaveGrid
from twm_model.physics.drive import Drive
from twm_model.physics.steady_state import ideal as steady_state
from twm_model.physics.steady_state import nonideal, nonideal_solver

DRIVE = Drive.symmetric(150.0, 40.8e3)
GRID = WaveGrid((1, 3, 5), 50, 250)


def _split(motor, delta_f, f_ideal=39.96e3):
    """Split the stator pair to f_ideal ± Δf/2 as (5.10) does (W = diag of frequency ratios, λ ∝ f²)."""
    lam = motor.stator.lam[0]
    motor.stator.lam = lam * np.array([(1 + delta_f / 2 / f_ideal) ** 2, (1 - delta_f / 2 / f_ideal) ** 2])
    return motor


def _rotate(motor, n_dtheta):
    """Shift the electrode patterns by Δθ against the modes (5.1.1): Θ̃ → R(NΔθ) Θ̃."""
    c, s = np.cos(n_dtheta), np.sin(n_dtheta)
    motor.stator.theta = np.array([[c, -s], [s, c]]) @ motor.stator.theta
    motor.stator.theta_sensor = np.array([[c, -s], [s, c]]) @ motor.stator.theta_sensor
    return motor


def test_reproduces_ideal_solver_and_higher_harmonics_vanish(synthetic_motor):
    """With Δf = 0, Δθ = 0, equal amplitudes and ±90°, the non-ideal solver reproduces the ideal one."""
    motor = synthetic_motor()
    for direction in (1, -1):
        drive = Drive.symmetric(150.0, 40.8e3, direction)
        ideal = steady_state.operating_point(motor, drive, 0.3)
        general = nonideal.operating_point(motor, drive, 0.3, GRID)
        assert general.converged
        # the two discretise the circumference differently (one phase-shifted trajectory vs 50 points)
        assert general.speed == pytest.approx(ideal.speed, rel=2e-3)
        assert general.input_power == pytest.approx(ideal.input_power, rel=2e-3)
        assert np.allclose(general.stator_modal, ideal.stator_modal, rtol=0, atol=3e-3 * abs(ideal.stator_modal[0]))
        assert np.abs(general.stator_harmonics[1:]).max() < 1e-9 * np.abs(general.stator_harmonics[0]).max()
        assert general.standing_wave_ratio < 1e-9


def test_split_modes_diverge_and_only_odd_harmonics_appear(synthetic_motor):
    """Growing Δf splits the two modal amplitudes (Figure 5.2a); harmonics 3 and 5 appear, 2 and 4 never."""
    ratios = []
    for delta_f in (0.0, 100.0, 200.0):
        op = nonideal.operating_point(_split(synthetic_motor(), delta_f), DRIVE, 0.0, GRID)
        assert op.converged
        z = np.abs(op.stator_harmonics)
        ratios.append(z[0].max() / z[0].min())
        if delta_f > 0:
            assert z[1].max() > 1e-5 * z[0].max()  # third harmonic present
        assert z[2].max() < z[1].max() or delta_f == 0
    assert ratios[0] == pytest.approx(1.0, abs=1e-9)
    assert ratios[0] < ratios[1] < ratios[2]
    with pytest.raises(ValueError, match="odd"):
        WaveGrid((1, 2, 3))


def test_mode_rotation_only_rotates_phases(synthetic_motor):
    """Figure 5.2b: with split modes, rotating the modes against the electrodes leaves the magnitudes of
    all modal Fourier coefficients unchanged and only rotates their phases."""
    base = nonideal.operating_point(_split(synthetic_motor(), 200.0), DRIVE, 0.2, GRID)
    for n_dtheta in (np.pi / 8, np.pi / 4):
        rotated = nonideal.operating_point(_rotate(_split(synthetic_motor(), 200.0), n_dtheta), DRIVE, 0.2, GRID)
        assert rotated.converged
        # exact in the continuum; the march grid is not shift-invariant, so to its accuracy (~1e-5)
        scale = np.abs(base.stator_harmonics[0]).max()
        assert np.allclose(np.abs(rotated.stator_harmonics), np.abs(base.stator_harmonics), rtol=1e-3,
                           atol=1e-4 * scale)
        assert rotated.speed == pytest.approx(base.speed, rel=1e-4)
        phase_shift = np.angle(rotated.stator_harmonics[0] / base.stator_harmonics[0])
        assert abs(phase_shift[0]) > 1e-3


def test_energy_balance_with_voltage_harmonics(synthetic_motor):
    """P_in over all harmonics (2.75) closes against P_out and the losses, also with drive harmonics."""
    drive = Drive(150.0, 140.0, 40.8e3, np.deg2rad(80), harmonics=((3, 15.0, 0.3, 12.0, 1.2),))
    op = nonideal.operating_point(_split(synthetic_motor(), 178.0), drive, 0.25, GRID)
    assert op.converged
    assert op.balance_error < 5e-3  # the march's O(Δt), see test_ideal_solver
    voltage_only = nonideal.operating_point(_split(synthetic_motor(), 178.0), Drive(150.0, 140.0, 40.8e3,
                                                                                    np.deg2rad(80)), 0.25, GRID)
    assert abs(op.input_power - voltage_only.input_power) > 1e-3 * op.input_power  # the harmonic draws power


def test_jacobian_matches_finite_differences(synthetic_motor):
    motor = _split(synthetic_motor(), 178.0)
    drive = Drive(150.0, 150.0, 40.8e3, np.deg2rad(70))
    op = nonideal.operating_point(motor, drive, 0.2, GRID)
    prob = nonideal.problem(motor, drive, 0.2, GRID)
    x_scale, r_scale = nonideal._scales(prob, op.solution.x)
    x = op.solution.x * (1 + 0.01 * np.sin(np.arange(op.solution.x.size)))
    _, jac, _ = nonideal_solver.residual(prob, x)
    fd = np.empty_like(jac)
    for m in range(x.size):
        e = np.zeros(x.size)
        e[m] = 1e-6 * x_scale[m]
        fd[:, m] = (nonideal_solver.residual(prob, x + e, False)[0] - nonideal_solver.residual(prob, x - e, False)[0]
                    ) / (2 * e[m])
    scaled = jac * x_scale[None, :] / r_scale[:, None]
    fd_scaled = fd * x_scale[None, :] / r_scale[:, None]
    assert np.max(np.abs(scaled - fd_scaled)) < 1e-4 * np.max(np.abs(scaled))


def test_warm_start_reuses_the_jacobian(synthetic_motor):
    motor = _split(synthetic_motor(), 178.0)
    first = nonideal.operating_point(motor, DRIVE, 0.2, GRID)
    second = nonideal.operating_point(motor, DRIVE, 0.22, GRID, warm=first)
    assert second.converged and second.solution.jacobian_evaluations == 0
    cold = nonideal.operating_point(motor, DRIVE, 0.22, GRID)
    assert second.speed == pytest.approx(cold.speed, rel=1e-6)
