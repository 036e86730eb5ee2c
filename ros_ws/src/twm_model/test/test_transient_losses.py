"""The transient's loss breakdown on the USR60's map (built by ``make maps``): never negative, through start-up,
load steps, a detuned drive and switch-off."""

import dataclasses

import pytest

from twm_model.physics.drive import Drive
from twm_model.physics.realtime import opmap, thermal
from twm_model.physics.realtime.transient import Load, MotorSimulator
from twm_model.physics.structure.presets import load_preset


@pytest.fixture(scope="module")
def simulator():
    m = opmap.load_or_build("usr60", "nom")
    return MotorSimulator(m, thermal.load_parameters(load_preset("usr60")), dt=1e-3, forced_air=True)


def test_every_transient_loss_is_never_negative(simulator):
    sim = simulator
    sim.reset()
    seen = []
    for frequency, torque, steps in ((40.6e3, 0.0, 300), (40.6e3, 0.2, 200), (40.6e3, 0.4, 200), (41.5e3, 0.1, 200),
                                     (39.6e3, 0.0, 200), (None, 0.0, 100)):
        sim.set_drive(None if frequency is None else Drive.symmetric(150.0, frequency))
        sim.set_load(Load(constant=torque))
        for _ in range(steps // 10):
            sim.step(10)
            seen.append(sim.losses())
    assert len(seen) > 100
    for losses in seen:
        for field in dataclasses.fields(losses):
            assert getattr(losses, field.name) >= 0.0, (field.name, losses)
    assert max(lo.friction for lo in seen) > 0.0 and max(lo.polymer_normal for lo in seen) > 0.0
