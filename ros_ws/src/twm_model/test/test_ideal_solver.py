"""Ideal-wave harmonic balance (thesis 2.2.5-2.2.7, 5.17) on a hand-made motor (synthetic_motor.py)."""

import numpy as np
import pytest

from twm_model.physics.drive import Drive
from twm_model.physics.steady_state import curves, ideal_solver
from twm_model.physics.steady_state import ideal as steady_state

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
    """P_in = P_out + Σ losses (5.39) at every point of a curve, within the march's time discretisation: each
    contact loss is integrated from the march itself (never negative), so the sum closes to O(Δt), < 0.5 %."""
    motor = synthetic_motor(two_sided=two_sided)
    drive = Drive.symmetric(150.0, 40.8e3, direction)
    curve = curves.speed_torque_curves(motor, drive)[0]
    assert len(curve.points) >= 5
    for op in curve.points:
        assert op.balance_error < 5e-3
        assert op.input_power > 0 and op.losses.stator > 0 and op.losses.polymer_normal > 0
        assert op.losses.numerical < 1e-3 * op.input_power  # γ_ω is negligible (2.2.2)
        assert np.sign(op.speed) == direction  # phase_b = +π/2 gives positive speed here


def test_speed_falls_and_slip_grows_with_torque(synthetic_motor):
    curve = curves.speed_torque_curves(synthetic_motor(), DRIVE)[0]
    points = [op for op in curve.points if op.load_torque <= 0.6]
    assert len(points) >= 7 and curve.stable.all()
    assert np.all(np.diff([op.speed for op in points]) < 0)
    assert points[0].stick_fraction > 0.9 > 0.5 > points[-1].stick_fraction  # 5.4: sticks at no load
    # 5.6: friction "starts out low" (a sliver of slip at no load) and grows with the slip region
    friction = np.array([op.losses.friction for op in points])
    assert 0.0 <= friction[0] < 0.01 * friction[-1]
    assert np.all(np.diff(friction[[op.load_torque >= 0.1 for op in points]]) > 0)


def test_friction_loss_is_not_negative_where_the_contact_sticks(synthetic_motor):
    """At no load almost all of the contact sticks; the friction loss (5.36) there is small and positive.
    Taken as the difference of the analytic slip power and the spectral shear loss it came out at -0.8 mW."""
    op = steady_state.operating_point(synthetic_motor(), DRIVE, 0.0)
    assert op.stick_fraction > 0.9
    assert 0.0 < op.losses.friction < 1e-2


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
