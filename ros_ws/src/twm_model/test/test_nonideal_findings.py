"""The thesis's non-ideal findings on the mock Shinsei (Δf = 178 Hz, Table 5.4): phase control (5.1.1) and
the ideal/non-ideal comparison of 5.5.1. The figures are printed (pytest -s) for the README and the notes."""

import numpy as np
import pytest

from twm_model.physics.drive import Drive
from twm_model.physics.steady_state import curves, nonideal
from twm_model.physics.structure.motor import build_motor

RPM = 2 * np.pi / 60
PHASES_DEG = [90, 75, 60, 45, 30, 15, 5, -5, -15, -30, -45, -60, -75, -90]


@pytest.fixture(scope="module")
def split():
    return build_motor("mock_shinsei", rotor="0.125", drive_voltage=150.0, ideal=False)


@pytest.fixture(scope="module")
def ideal():
    return build_motor("mock_shinsei", rotor="0.125", drive_voltage=150.0)


def test_phase_control_slows_the_motor_toward_zero_and_reverses_it(split):
    """Speed falls toward zero as phase_b goes from 90° toward 0° and reverses for negative phases (no load,
    150 V, 41.9 kHz). Between 45° and 30° the branch folds (the wave turns from mostly traveling to mostly
    standing, ρ 0.1 -> 0.8): the sweep restarts on the other branch (nonideal.phase_sweep)."""
    points = nonideal.phase_sweep(split, 150.0, 41.9e3, np.deg2rad(PHASES_DEG))
    print("\nphase sweep, mock Shinsei 0.125 in, 150 V, 41.9 kHz, no load: phase [deg], speed [rpm], rho")
    for deg, p in zip(PHASES_DEG, points, strict=True):
        print(f"  {deg:4d} {p.speed / RPM:8.1f} {p.standing_wave_ratio:5.2f}")
    assert all(p.converged for p in points)
    speed = {deg: p.speed for deg, p in zip(PHASES_DEG, points, strict=True)}
    assert all(speed[d] > 0 for d in PHASES_DEG if d > 0) and all(speed[d] < 0 for d in PHASES_DEG if d < 0)
    for side in (1, -1):  # |speed| falls monotonically from 60° toward 0° on each side
        magnitudes = [abs(speed[side * d]) for d in (60, 45, 30, 15, 5)]
        assert all(b < a for a, b in zip(magnitudes, magnitudes[1:], strict=False))
    assert abs(speed[5]) < 0.05 * abs(speed[90]) and abs(speed[90]) > 100 * RPM
    # a standing wave at small phases, a traveling one at ±90°
    assert points[PHASES_DEG.index(5)].standing_wave_ratio > 0.9
    assert points[0].standing_wave_ratio < 0.1 and points[-1].standing_wave_ratio < 0.1


def test_non_ideal_curves_coincide_with_the_ideal_ones_at_the_higher_frequencies(split, ideal):
    """5.5.1: for the mock Shinsei the non-ideal curves nearly coincide with the ideal ones at the higher
    drive frequencies; at 41.7 kHz the thesis's non-ideal peak efficiency was about 2 points lower. Here it is
    lower too, by more (49 -> 35 %): the non-ideal branch ends under load at ~23 N cm, before the efficiency
    peak. It looks like a turning point rather than a solver failure: in 4 mN m steps, continuation converges
    up to 22.8 N cm while the speed falls ever faster and the standing part grows (ρ 0.115 -> 0.146)."""
    rows = {}
    print("\nmock Shinsei 0.125 in, 150 V: f [kHz], ideal / non-ideal no-load speed [rpm], stall torque [N cm], "
          "peak efficiency [%]")
    for f in (41.7e3, 42.5e3, 43.5e3):
        drive = Drive.symmetric(150.0, f)
        a, b = curves.speed_torque_curves(ideal, drive)[0], curves.speed_torque_curves(split, drive, "nonideal")[0]
        rows[f] = (a, b)
        print(f"  {f / 1e3:.1f}  {a.no_load_speed / RPM:6.1f} / {b.no_load_speed / RPM:6.1f}"
              f"  {100 * a.stall_torque:5.1f} / {100 * b.stall_torque:5.1f}"
              f"  {100 * a.peak_efficiency:5.1f} / {100 * b.peak_efficiency:5.1f}  ({b.end})")
    for f in (42.5e3, 43.5e3):
        a, b = rows[f]
        assert b.no_load_speed == pytest.approx(a.no_load_speed, rel=0.05)
        assert b.stall_torque == pytest.approx(a.stall_torque, rel=0.05)
        assert abs(b.peak_efficiency - a.peak_efficiency) < 0.01
    a, b = rows[41.7e3]
    assert b.no_load_speed == pytest.approx(a.no_load_speed, rel=0.05)
    assert b.peak_efficiency < a.peak_efficiency
