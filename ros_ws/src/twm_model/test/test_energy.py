"""Energy bookkeeping on random operating points (hypothesis): every loss of the breakdown (5.40) is >= 0
and the six-way breakdown plus the output power (and the numerical damping γ_ω Ω² of 2.40) closes on the
input power within 0.5 % (5.39)."""

from functools import lru_cache

import numpy as np
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

from twm_model.physics.drive import Drive
from twm_model.physics.steady_state import ideal as steady_state
from twm_model.physics.steady_state import nonideal
from twm_model.physics.structure.motor import build_motor
from twm_model.physics.structure.presets import load_preset

SIX = ("dielectric", "stator", "rotor", "polymer_normal", "polymer_shear", "friction")
MOTORS = (("usr60", "nom"), ("usr60", "0.125"), ("mock_shinsei", "0.125"), ("one_sided", "0.150"),
          ("one_sided", "0.180"), ("two_sided", "0.190"))


@lru_cache(maxsize=32)
def _motor(name, rotor, track, voltage, ideal=True):
    return build_motor(load_preset(name, rotor, track=track), drive_voltage=voltage, ideal=ideal)


def _check(op):
    losses = op.losses
    for name in SIX + ("numerical",):
        assert getattr(losses, name) >= 0.0, (name, losses)
    assert losses.piezoelectric == 0.0  # the measured damping's coupling is real
    six = sum(getattr(losses, n) for n in SIX)
    # γ_ω Ω² (2.40), the convergence aid's "bearing", is no loss of the six: at most ~0.2 % of P_in at the
    # rated drive, 0.41 % found at no load and 100 V (two-sided 0.190, where P_in is smallest)
    assert losses.numerical <= 5e-3 * op.input_power
    assert abs(op.input_power - op.output_power - losses.numerical - six) <= 5e-3 * op.input_power, (
        op.input_power, op.output_power, losses)


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(motor=st.sampled_from(MOTORS), track=st.sampled_from(("a_priori", "calibrated")),
       voltage=st.sampled_from((100.0, 150.0, 175.0, 200.0)), detune=st.floats(1.01, 1.12),
       load=st.floats(0.0, 0.9))
def test_losses_are_never_negative_and_close_on_the_input_power(motor, track, voltage, detune, load):
    m = _motor(*motor, track, voltage)
    f_res = float(np.sqrt(m.stator.lam.real.mean()) / (2 * np.pi))
    drive = Drive.symmetric(voltage, detune * f_res)
    problem, _, _ = steady_state.ideal_problem(m, drive)
    op = steady_state.operating_point(m, drive, load * problem.friction_torque)
    assume(op.converged)
    _check(op)


@settings(max_examples=6, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(motor=st.sampled_from((("mock_shinsei", "0.125"), ("one_sided", "0.170"))),
       detune=st.floats(1.02, 1.08), load=st.floats(0.0, 0.5), phase=st.floats(50.0, 90.0))
def test_the_non_ideal_breakdown_too(motor, detune, load, phase):
    """Split modes, mode rotation and a phase off quadrature (a standing part): the same bookkeeping."""
    m = _motor(*motor, "calibrated", 150.0, ideal=False)
    f_res = float(np.sqrt(m.stator.lam.real.mean()) / (2 * np.pi))
    drive = Drive(150.0, 150.0, detune * f_res, np.deg2rad(phase))
    op = nonideal.operating_point(m, drive, load * 0.2)
    assume(op.converged)
    _check(op)
