"""Ideal-wave harmonic balance (thesis 2.2.5-2.2.7, 5.17) on a hand-made motor (synthetic_motor.py)."""

import numpy as np
import pytest

from twm_model.physics.drive import Drive
from twm_model.physics.steady_state import ideal as steady_state
from twm_model.physics.steady_state import ideal_solver

DRIVE = Drive.symmetric(150.0, 40.8e3)


def _fd_jacobian(problem, y, rel=1e-6):
    x_scale, _ = ideal_solver._scales(problem)
    jac = np.empty((6, 6))
    for m in range(6):
        e = np.zeros(6)
        e[m] = rel * x_scale[m]
        jac[:, m] = (ideal_solver.residual(problem, y + e)[0] - ideal_solver.residual(problem, y - e)[0]) / (2 * e[m])
    return jac


@pytest.mark.parametrize("torque", [0.0, 0.3, 0.55])
def test_jacobian_matches_finite_differences(torque, synthetic_motor):
    problem, _, _ = steady_state.ideal_problem(synthetic_motor(), DRIVE, torque)
    y = ideal_solver.state_vector(ideal_solver.solve(problem))
    for point in (y, y * np.array([0.97, 1.0, 1.1, 0.9, 1.02, 0.95])):
        _, jac, _ = ideal_solver.residual(problem, point)
        x_scale, r_scale = ideal_solver._scales(problem)
        scaled = jac * x_scale[None, :] / r_scale[:, None]
        fd = _fd_jacobian(problem, point) * x_scale[None, :] / r_scale[:, None]
        assert np.max(np.abs(scaled - fd)) < 1e-4 * np.max(np.abs(scaled))


@pytest.mark.parametrize("two_sided", [False, True])
@pytest.mark.parametrize("direction", [1, -1])
def test_energy_balance_closes(two_sided, direction, synthetic_motor):
    """P_in = P_out + Σ losses (5.39) at every converged point of a curve."""
    motor = synthetic_motor(two_sided=two_sided)
    curve = steady_state.torque_curve(motor, Drive.symmetric(150.0, 40.8e3, direction), np.linspace(0, 1.2, 13))
    good = [op for op in curve if op.converged]
    assert len(good) >= 5
    for op in good:
        assert op.balance_error < 1e-6
        assert op.input_power > 0 and op.losses.stator > 0 and op.losses.polymer_normal > 0
        assert op.losses.numerical < 1e-3 * op.input_power  # γ_ω is negligible (2.2.2)
        assert np.sign(op.speed) == direction  # phase_b = +π/2 gives positive speed here


def test_speed_falls_and_slip_grows_with_torque(synthetic_motor):
    curve = steady_state.torque_curve(synthetic_motor(), DRIVE, np.linspace(0, 0.6, 7))
    speeds = [op.speed for op in curve]
    assert all(op.converged for op in curve)
    assert np.all(np.diff(speeds) < 0)
    assert curve[0].stick_fraction > 0.9 > 0.5 > curve[-1].stick_fraction  # 5.4: sticks at no load
    friction = [op.losses.friction for op in curve]
    assert np.all(np.diff(friction) > 0)


def test_stall_is_reported_not_raised(synthetic_motor):
    problem, _, _ = steady_state.ideal_problem(synthetic_motor(), DRIVE)
    op = steady_state.operating_point(synthetic_motor(), DRIVE, 1.5 * problem.friction_torque)
    assert not op.converged
    assert "load exceeds" in op.message or "failed" in op.message or "maximum" in op.message
    assert op.output_power == 0.0


def test_warm_and_cold_starts_agree(synthetic_motor):
    motor = synthetic_motor()
    cold = steady_state.operating_point(motor, DRIVE, 0.4)
    near = steady_state.operating_point(motor, DRIVE, 0.35)
    warm = steady_state.operating_point(motor, DRIVE, 0.4, warm=near)
    assert cold.converged and warm.converged
    assert warm.speed == pytest.approx(cold.speed, rel=1e-8)
    assert warm.iterations < cold.iterations


def test_time_discretisation_converges(synthetic_motor):
    """250 steps per period (5.1.3) is within 1 % of a 4x finer march."""
    motor = synthetic_motor()
    coarse = steady_state.operating_point(motor, DRIVE, 0.4)
    fine = steady_state.operating_point(motor, DRIVE, 0.4, n_steps=1000)
    assert coarse.speed == pytest.approx(fine.speed, rel=1e-2)
    assert coarse.input_power == pytest.approx(fine.input_power, rel=1e-2)


def test_non_ideal_drive_is_refused(synthetic_motor):
    with pytest.raises(ValueError, match="not an ideal traveling wave"):
        steady_state.ideal_problem(synthetic_motor(), Drive(150.0, 150.0, 40.8e3, np.deg2rad(60)))
    with pytest.raises(ValueError, match="not an ideal traveling wave"):
        steady_state.ideal_problem(synthetic_motor(), Drive(150.0, 120.0, 40.8e3, np.pi / 2))


def test_profiles_show_stick_and_slip(synthetic_motor):
    op = steady_state.operating_point(synthetic_motor(), DRIVE, 0.4, profiles=True)
    prof = op.profiles
    assert prof["f_w"].shape == (7, 250)
    in_contact = prof["f_w"] > 0
    slipping = in_contact & ~prof["stick"]
    # where slipping the traction sits on the friction limit (2.52)
    assert np.allclose(np.abs(prof["f_v"][slipping]), prof["f_max"][slipping])
    assert np.all(np.abs(prof["f_v"][prof["stick"]]) <= prof["f_max"][prof["stick"]] + 1e-9)
    assert slipping.any() and (in_contact & prof["stick"]).any()
