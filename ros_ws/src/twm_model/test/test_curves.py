"""Speed-torque curves by arclength continuation (steady_state.curves): every curve runs to where its branch
really ends and says why: friction capacity, fold, zero speed or solver failure."""

from types import SimpleNamespace

import numpy as np
import pytest

from twm_model.physics.drive import Drive
from twm_model.physics.steady_state import curves
from twm_model.physics.steady_state.nonideal import NonIdealBranch
from twm_model.physics.structure.motor import build_motor
from twm_model.physics.structure.presets import load_preset


class ToyBranch:
    """A one-unknown family: the load τ = g(m) at speed m (g is the speed-torque curve), a stick fraction
    s(m) and a region of loads where the 'solver' fails."""

    friction_torque = 2.0

    def __init__(self, g, dg, stick, broken=(np.inf, np.inf), cold=True):
        self.g, self.dg, self.stick, self.broken, self.cold = g, dg, stick, broken, cold

    def residual(self, y, load, with_jacobian=True):
        m = y[0]
        res = np.array([load - self.g(m)])
        if self.broken[0] < load < self.broken[1]:
            res = np.array([np.nan])
        return res, np.array([[-self.dg(m)]]), np.array([1.0]), None

    def scales(self, y):
        return np.ones(1), 1.0, np.ones(1)

    @staticmethod
    def motion(y):
        return float(y[0])

    def solve(self, load, y0=None):
        if not self.cold or self.broken[0] < load < self.broken[1]:
            return None
        grid = np.linspace(2.0, 0.0, 20001)  # the fast-side state of that load
        k = np.argmax(self.g(grid) >= load)
        return np.array([grid[k]]) if self.g(grid[k]) >= load else None

    def point(self, y, load, response):
        m = float(y[0])
        return SimpleNamespace(load_torque=load, speed=m, stick_fraction=self.stick(m), output_power=load * m,
                               input_power=10.0, efficiency=load * m / 10.0)


def _toy(kind):
    sticky = lambda m: 0.5  # noqa: E731
    if kind == "fold":  # τ = m (2 - m): maximum 1 at m = 1, then less torque at lower speed
        return ToyBranch(lambda m: m * (2 - m), lambda m: 2 - 2 * m, sticky)
    if kind == "linear":  # τ = 2 - m: rises all the way to zero speed
        return ToyBranch(lambda m: 2 - m, lambda m: -1.0, sticky)
    if kind == "capacity":  # as linear, but the contact slips fully toward the end
        return ToyBranch(lambda m: 2 - m, lambda m: -1.0, lambda m: m / 2)
    raise ValueError(kind)


@pytest.mark.parametrize("kind, end, stall", [("fold", "fold", 1.0), ("linear", "zero speed", 2.0),
                                              ("capacity", "friction capacity", 2.0)])
def test_each_curve_end_is_labelled(kind, end, stall):
    curve = curves.trace(_toy(kind), np.array([2.0]))
    assert curve.end == end
    assert curve.stall_torque == pytest.approx(stall, rel=2e-3)
    assert curve.no_load_speed == pytest.approx(2.0)


def test_past_a_fold_the_states_are_marked_unstable():
    curve = curves.trace(_toy("fold"), np.array([2.0]))
    speed = np.array([p.speed for p in curve.points])
    assert curve.stable[speed > 1.02].all() and not curve.stable[speed < 0.98].any()
    assert curve.max_power == pytest.approx(max(p.output_power for p in curve.points if p.speed >= 1.0))


def test_a_failed_continuation_is_resumed_by_a_cold_start_and_a_dead_end_is_a_solver_failure():
    gap = ToyBranch(lambda m: 2 - m, lambda m: -1.0, lambda m: 0.5, broken=(1.0, 1.1))
    resumed = curves.trace(gap, np.array([2.0]))
    assert resumed.end == "zero speed" and len(resumed.restarts) == 1 and 1.1 <= resumed.restarts[0] <= 1.2
    assert resumed.stall_torque == pytest.approx(2.0, rel=2e-3)
    dead = ToyBranch(lambda m: 2 - m, lambda m: -1.0, lambda m: 0.5, broken=(1.0, 9.0))
    failed = curves.trace(dead, np.array([2.0]))
    assert failed.end == "solver failure" and failed.stall_torque < 1.0
    assert "no cold start beyond it converged" in failed.detail


@pytest.fixture(scope="module")
def mock_nonideal():
    motor = build_motor("mock_shinsei", rotor="0.125", drive_voltage=150.0, ideal=False)
    drive = Drive.symmetric(150.0, 41.9e3)
    return motor, drive, curves.speed_torque_curves(motor, drive, "nonideal")


def test_the_non_ideal_mock_curve_runs_to_its_true_end(mock_nonideal):
    """Beyond the reported stall no steady state of positive speed exists: a cold start there fails. (The
    natural continuation in torque stopped at 26 N cm where a cold start at 27 N cm still converged.)"""
    motor, drive, found = mock_nonideal
    curve = found[0]
    assert curve.end in ("friction capacity", "fold", "zero speed")
    branch = NonIdealBranch(motor, drive)
    beyond = branch.solve(1.05 * curve.stall_torque)
    assert beyond is None
    assert curve.stall_torque > 0.3


def test_a_friction_limited_curve_ends_at_mu_f_r():
    motor = build_motor(load_preset("usr60", "0.125", track="a_priori"), drive_voltage=150.0)
    curve = curves.speed_torque_curves(motor, Drive.symmetric(150.0, 40.8e3))[0]
    assert curve.end == "friction capacity"
    assert curve.stall_torque == pytest.approx(curve.friction_torque, rel=0.03)
    assert curve.points[-1].stick_fraction < curves.CAPACITY_SLIP


def test_every_no_load_state_is_reported_running_ones_first_each_from_its_stable_end():
    """The two-sided motor at 32.2 kHz (0.180 in rotors, 175 V_p) has a locked state (full contact, rotor at
    rest; the downward frequency sweep lands on it) and a running loop whose cold-start end is unstable (its
    speed rises with the load): the loop is reported from its other, stable no-load end."""
    motor = build_motor("two_sided", rotor="0.180", drive_voltage=175.0)
    found = curves.speed_torque_curves(motor, Drive.symmetric(175.0, 32.2e3))
    assert len(found) >= 2
    running, locked = found[0], found[-1]
    assert locked.points[0].contact_fraction > curves.LOCKED_CONTACT and locked.no_load_speed < 1e-3
    assert running.points[0].contact_fraction < curves.LOCKED_CONTACT and running.no_load_speed > 5.0
    assert "other no-load end" in running.detail
    assert abs(running.points[1].speed) <= abs(running.points[0].speed) * (1 + 1e-9)
    assert running.end == "fold" and running.stall_torque > 0.3
