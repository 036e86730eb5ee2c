"""Test helper: long warm-up runs of the motor physics driven by the driver logic, in one process, no ROS.

The same pieces as the two nodes — :class:`twm_model.physics.realtime.transient.MotorSimulator` and
:class:`twm_driver_emu.driver.Driver`, exchanging what ElectricalFeedback and DriveCommand carry once per
control period — without the middleware, so that an hour of motor time takes about a minute. Used for the
thermal narrative of Figure 3.41 over longer runs than the real-node tests can afford.
"""

import dataclasses
from dataclasses import dataclass

from twm_driver_emu.driver import Command, Driver, Feedback, load_config
from twm_model.physics.drive import Drive
from twm_model.physics.realtime import opmap, thermal
from twm_model.physics.realtime.transient import MotorSimulator
from twm_model.physics.structure.presets import load_preset

KELVIN = 273.15


@dataclass
class Sample:
    t: float  # [s]
    stator: float  # [degC]
    housing: float  # [degC]
    frequency: float  # [Hz]
    resonance: float  # [Hz]
    speed: float  # [rad/s]
    sensor: float  # [V]
    input_power: float  # [W]


def warm_up(duration, *, rotor="0.115", ambient=22.0, cooling="natural", valve_at=None, speed=12.0,
            period=0.01, sample_every=1.0):
    """Run the USR60 under the Shinsei-style driver (amplitude hold, open-loop speed input ``speed`` [rad/s]).

    Parameters
    ----------
    duration : float
        [s] of motor time.
    cooling : {"natural", "forced_air"}
    valve_at : float, optional
        Switch to forced air at this time [s] (the thesis opened the valve at 300 s).
    period : float
        Control period [s] (the node's publish period).

    Returns
    -------
    list of Sample, one per ``sample_every`` seconds.
    """
    m = opmap.load_or_build("usr60", rotor)
    sim = MotorSimulator(m, thermal.load_parameters(load_preset("usr60", rotor)), dt=1e-3,
                         ambient=ambient + KELVIN, forced_air=cooling == "forced_air")
    driver = Driver(load_config("usr60", rotor), command_timeout=0.0)  # one command, held for the whole run
    driver.command(Command(t=0.0, enable=True, direction=1, speed_setpoint=speed))
    steps = int(round(period / sim.dt))
    n = int(round(duration / period))
    every = int(round(sample_every / period))
    out = []
    for k in range(n):
        t = k * period
        if valve_at is not None and t >= valve_at:
            sim.set_thermal_boundary(forced_air=True)
        driver.temperature_sample(t, sim.thermal.temperatures[0] - KELVIN)  # the thermistor on the stator hub
        applied, _ = driver.update(Feedback(t=t, **dataclasses.asdict(sim.snapshot().terminals)))
        if applied.enable:
            sim.set_drive(Drive(applied.amplitude_a, applied.amplitude_b, applied.frequency, applied.phase_b))
        else:
            sim.set_drive(None)
        sim.step(steps)
        if k % every == 0:
            s = sim.snapshot()
            out.append(Sample(t=t, stator=s.stator_temperature - KELVIN, housing=s.housing_temperature - KELVIN,
                              frequency=s.drive_frequency, resonance=s.stator_resonance, speed=s.speed,
                              sensor=s.terminals.sensor_amplitude, input_power=s.input_power))
    return out
