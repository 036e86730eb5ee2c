"""Lumped thermal network (twm_model.physics.realtime.thermal)."""

import numpy as np
import pytest

from twm_model.physics.realtime.thermal import ThermalNetwork, ThermalParameters, heat_split
from twm_model.physics.steady_state.performance import Losses

PARAMS = ThermalParameters(c_stator=30.0, c_rotor=20.0, c_housing=110.0, g_stator_housing=0.6,
                           g_rotor_housing=0.1, g_stator_rotor=0.2, g_housing_ambient=0.2,
                           g_stator_air=0.5, g_rotor_air=0.3)
AMBIENT = 295.15


def test_exact_stepping_is_step_size_independent():
    a, b = ThermalNetwork(PARAMS, AMBIENT), ThermalNetwork(PARAMS, AMBIENT)
    for _ in range(600):
        a.step((6.0, 3.0), 0.5)
    for _ in range(3):
        b.step((6.0, 3.0), 100.0)
    assert np.allclose(a.temperatures, b.temperatures, rtol=0, atol=1e-9)


def test_energy_is_conserved():
    """Heat in = heat stored + heat out to ambient and air, integrated over a run."""
    net = ThermalNetwork(PARAMS, AMBIENT, forced_air=True, air_temperature=AMBIENT - 5)
    cap = np.array([PARAMS.c_stator, PARAMS.c_rotor, PARAMS.c_housing])
    dt, heat = 0.05, np.array([6.0, 3.0])
    out = 0.0
    start = cap @ net.temperatures
    for _ in range(20000):
        t0 = net.temperatures.copy()
        t1 = net.step(heat, dt)
        mid = 0.5 * (t0 + t1)  # trapezoid for the boundary flows
        out += dt * (PARAMS.g_housing_ambient * (mid[2] - AMBIENT)
                     + PARAMS.g_stator_air * (mid[0] - (AMBIENT - 5)) + PARAMS.g_rotor_air * (mid[1] - (AMBIENT - 5)))
    stored = cap @ net.temperatures - start
    assert stored + out == pytest.approx(heat.sum() * dt * 20000, rel=1e-4)


def test_steady_state_and_cooling():
    natural = ThermalNetwork(PARAMS, AMBIENT)
    forced = ThermalNetwork(PARAMS, AMBIENT, forced_air=True)
    hot = natural.steady_state((6.0, 3.0))
    cool = forced.steady_state((6.0, 3.0))
    assert np.all(hot > cool) and np.all(cool > AMBIENT)
    # all the heat leaves through the housing without forced air: T_h - T_amb = P / G_ha
    assert hot[2] - AMBIENT == pytest.approx(9.0 / PARAMS.g_housing_ambient)
    for _ in range(200):
        natural.step((6.0, 3.0), 60.0)
    assert np.allclose(natural.temperatures, hot, atol=1e-6)
    assert natural.time_constants()[0] > forced.time_constants()[0]


def test_heat_split_puts_polymer_losses_on_the_rotor():
    losses = Losses(dielectric=1.0, piezoelectric=0.1, stator=2.0, rotor=0.5, polymer_normal=1.5,
                    polymer_shear=0.2, friction=2.0)
    q = heat_split(losses)
    assert q == pytest.approx([1.0 + 0.1 + 2.0 + 1.0, 0.5 + 1.5 + 0.2 + 1.0])
    assert sum(q) == pytest.approx(losses.total)


def test_bad_parameters_are_named():
    with pytest.raises(ValueError, match="g_housing_ambient"):
        ThermalParameters(**{**PARAMS.__dict__, "g_housing_ambient": -1.0})
