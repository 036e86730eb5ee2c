"""The driver logic reproduces its recorded outputs exactly (a guard for refactoring and optimisation).

Long, rich input sequences (start-up sweep, tracking, speed steps, reversal, every tracking and speed mode,
encoder on and off, fault injections and clears, over-temperature, supply sag, command timeout, run-time
configuration changes, feedback loss) are run in closed loop with the unit-test double of the motor
(driver_plant_double.py). Every output of the driver — each ``update``'s Applied and every Status field,
``inject``'s answer, ``off``'s outputs — is one record line (``repr``, so floats are compared bit for bit).
``data/driver_golden.json.gz`` holds each line's CRC-32 and every ``SPARSE``-th line in full.

Regenerate it only for an intended change of behaviour, and say so in the commit:

    .venv/bin/python ros_ws/src/twm_driver_emu/test/test_driver_golden.py --write
"""

import base64
import dataclasses
import gzip
import json
import math
import pathlib
import sys
import zlib

import numpy as np
import pytest
from driver_plant_double import PlantDouble, run

from twm_driver_emu.driver import Command, Driver, Feedback, Injection, SpeedMode, TrackingMode, load_config

GOLDEN = pathlib.Path(__file__).resolve().parent / "data" / "driver_golden.json.gz"
SPARSE = 250  # every this many lines is stored in full
APPLIED_FIELDS = ("enable", "amplitude_a", "amplitude_b", "frequency", "phase_b")
STATUS_FIELDS = (
    "t", "state", "state_name", "tracking_mode", "speed_mode", "frequency", "amplitude_a", "amplitude_b", "phase_b",
    "speed_setpoint", "speed_measured", "sensor_amplitude_target", "sensor_amplitude", "sensor_phase",
    "resonance_estimate", "frequency_floor", "supply_voltage", "supply_current", "motor_temperature", "fault_flags",
    "active_faults", "level", "message", "notes", "values",
)  # fmt: skip
CFG = load_config("usr60")


def command(**kw):
    return Command(**{"t": 0.0, "enable": True, "direction": 1, "speed_setpoint": 20.0, **kw})


def line(applied, status):
    return repr(([getattr(applied, f) for f in APPLIED_FIELDS], [getattr(status, f) for f in STATUS_FIELDS]))


class Session:
    """A driver in closed loop with the test double; collects the record lines of everything it outputs."""

    def __init__(self, lines, cfg=CFG, plant=None, **driver_kw):
        self.lines = lines
        self.driver = Driver(cfg, **driver_kw)
        self.plant = plant or PlantDouble(k_hz=800.0)

    def run(self, seconds, cmd=None, **kw):
        for out, status, _ in run(self.driver, self.plant, seconds, cmd, **kw):
            self.lines.append(line(out, status))

    def inject(self, kind, active, magnitude=0.0):
        self.lines.append(repr(("inject", int(kind), active, magnitude, self.driver.inject(kind, active, magnitude))))

    def off(self, reason):
        self.lines.append(line(*self.driver.off(self.plant.t, reason)))

    def feed(self, fb):
        self.lines.append(line(*self.driver.update(fb)))

    def set_plant_temperature(self, celsius):
        self.plant.temperature = self.plant.ambient = celsius


def amplitude_hold(lines):
    """usr60 without encoder: modes, setpoints, reversal, faults, derating, timeouts, odd feedback."""
    s = Session(lines)
    cmd = command()
    s.run(0.3)  # no command yet
    s.run(6.0, cmd)  # sweep, then tracking
    s.run(3.0, command(speed_setpoint=10.0))
    s.run(3.0, command(speed_setpoint=25.0))
    s.run(1.0, command(speed_setpoint=0.0))  # idle
    s.run(2.0, cmd)  # sweeps again
    s.run(2.0, command(direction=-1))  # reversal without encoder: no wait
    s.run(2.0, cmd)
    s.run(3.0, command(tracking_mode=TrackingMode.PHASE_LOCK, speed_setpoint=10.0))
    s.run(3.0, command(tracking_mode=TrackingMode.FIXED_FREQUENCY, fixed_frequency=41500.0))
    s.run(1.0, command(tracking_mode=TrackingMode.FIXED_FREQUENCY, fixed_frequency=50000.0))  # outside the band
    s.run(0.5, command(tracking_mode=TrackingMode.FIXED_FREQUENCY, fixed_frequency=math.nan))
    s.run(2.0, cmd)
    s.run(0.5, command(tracking_mode=7, speed_mode=9))  # unknown modes
    s.run(0.5, command(speed_mode=SpeedMode.VIA_FREQUENCY))  # closed loop without encoder
    s.run(0.3, command(speed_setpoint=math.nan))
    s.run(12.0, cmd, heat=0.5)  # the resonance falls: the hold follows it
    s.run(0.2, command(enable=False))
    s.run(3.0, cmd)
    s.run(1.0)  # command timeout
    s.run(3.0, cmd)
    s.inject(Injection.SENSOR_NOISY, True, 5.0)
    s.run(4.0, cmd)
    s.inject(Injection.SENSOR_NOISY, False)
    s.run(2.0, cmd)
    s.inject(Injection.SUPPLY_SAG, True, 0.3)
    s.run(3.0, cmd)
    s.inject(Injection.SUPPLY_SAG, True, 0.6)  # undervoltage lockout
    s.run(0.5, cmd)
    s.inject(Injection.SUPPLY_SAG, True, 1.5)  # refused
    s.inject(Injection.SUPPLY_SAG, False)
    s.run(3.0, cmd)
    s.inject(Injection.SENSOR_DISCONNECTED, True)
    s.run(0.5, cmd)
    s.inject(Injection.SENSOR_DISCONNECTED, False)
    s.run(3.0, cmd)
    s.inject(Injection.PHASE_LOST, True, 1.0)
    s.run(0.5, cmd)
    s.inject(Injection.PHASE_LOST, True, 0.5)  # refused
    s.inject(Injection.PHASE_LOST, False)
    s.run(0.1, command(enable=False))
    s.run(3.0, cmd)
    s.inject(Injection.PHASE_LOST, True, 0.0)
    s.run(0.3, cmd)
    s.inject(Injection.PHASE_LOST, False)
    s.run(2.0, cmd)
    s.inject(Injection.AMPLIFIER_FAULT, True)
    s.run(0.3, cmd)
    s.inject(Injection.AMPLIFIER_FAULT, False)
    s.inject(9, True)  # unknown
    s.inject(Injection.SENSOR_NOISY, True, math.inf)  # refused
    s.run(3.0, cmd)
    for celsius, seconds in ((67.5, 2.0), (76.0, 0.3), (72.0, 0.5), (69.0, 3.0)):  # derate, shut down, restart
        s.set_plant_temperature(celsius)
        s.run(seconds, cmd)
    s.set_plant_temperature(22.0)
    s.run(2.0, cmd)
    s.off("no electrical feedback for 0.52 s")
    s.run(2.0, cmd)
    s.driver.apply_config(CFG.with_overrides({"tracking.amplitude_gain_hz_per_s": 1000.0,
                                              "protection.noise_warn_fraction": 0.01}))
    s.run(2.0, cmd)
    s.run(2.0, cmd, thermistor=False)
    t = s.plant.t
    for k, fb in enumerate([
        Feedback(t=t + 0.01, sensor_available=False, current_amplitude_a=0.3, current_amplitude_b=0.3),
        Feedback(t=t + 0.02, sensor_amplitude=math.nan, sensor_phase=0.3, input_power=math.nan),
        Feedback(t=t + 0.02, sensor_amplitude=40.0, sensor_phase=0.3),  # the same stamp again
        Feedback(t=t + 0.01, sensor_amplitude=40.0, sensor_phase=0.3),  # older
        Feedback(t=t + 0.5, sensor_amplitude=40.0, sensor_phase=0.3, current_amplitude_a=math.inf),  # a gap
    ]):
        s.driver.command(command(t=t + 0.01 * (k + 1)))
        s.feed(fb)


def speed_loops(lines):
    """usr60 with the encoder: every speed mode under every tracking mode, reversal with wait, stall."""
    s = Session(lines, cfg=CFG.with_overrides({"output.min_voltage_peak": 30.0}), encoder=True)
    for tracking in TrackingMode:
        for mode in (SpeedMode.VIA_FREQUENCY, SpeedMode.VIA_PHASE, SpeedMode.VIA_AMPLITUDE, SpeedMode.OPEN_LOOP):
            s.run(2.5, command(speed_setpoint=15.0, speed_mode=mode, tracking_mode=tracking, fixed_frequency=40900.0))
    cmd = command(speed_setpoint=15.0, speed_mode=SpeedMode.VIA_FREQUENCY)
    s.run(3.0, cmd)
    s.plant.load_torque = 0.1
    s.run(2.0, cmd)
    s.plant.load_torque = 0.0
    s.run(3.0, dataclasses.replace(cmd, direction=-1))  # reversal: waits for the speed to fall
    s.run(3.0, dataclasses.replace(cmd, speed_mode=SpeedMode.VIA_PHASE))
    s.driver.encoder_enabled = False
    s.run(1.0, cmd)
    s.driver.encoder_enabled = True
    s.run(2.0, cmd)
    s.driver.apply_config(s.driver.cfg.with_overrides({"speed_loop.encoder_counts_per_rev": 4096,
                                                       "speed_loop.kp_frequency_hz": 10.0}))
    s.run(2.0, cmd)
    s.plant.load_torque = 3.0  # stall
    s.run(2.5, cmd)
    s.run(0.1, dataclasses.replace(cmd, enable=False))
    s.plant.load_torque = 0.0
    s.run(3.0, cmd)
    s.driver.command_timeout = 0.0
    s.run(0.3)


def pullouts(lines):
    """A wrong factory resonance and no squeal floor: pull-outs, recovery, the repeated-pull-out fault."""
    cfg = CFG.with_overrides({"frequency.nominal_resonance_hz": 38000.0,
                              "tracking.calibration_sensor_v": list(CFG.tracking.calibration_sensor_v[:-1]) + [1000.0],
                              }).with_rotor("0.095")
    s = Session(lines, cfg=cfg, encoder=True)
    s.run(12.0, command(speed_setpoint=1000.0))
    s = Session(lines, cfg=cfg.with_overrides({"protection.max_pullouts": 0}))
    s.run(6.0, command(speed_setpoint=1000.0), thermistor=False)


def electrical(lines):
    """No thermistor (estimate follows the frequency), current foldback and trip, stall without encoder."""
    s = Session(lines)
    s.run(5.0, command(), thermistor=False)
    s.run(10.0, command(), heat=0.3, thermistor=False)
    s = Session(lines)
    s.run(5.0, command())
    s.plant.capacitance = 45e-9  # above the current limit: foldback
    s.run(2.0, command())
    s = Session(lines, plant=PlantDouble(k_hz=800.0, capacitance=100e-9))  # above the trip level
    s.run(1.0, command())
    s = Session(lines)
    s.run(5.0, command())
    s.plant.k_hz = 150.0  # the amplitude cannot reach its target at the floor: stall
    s.run(4.0, command())


def other_presets(lines):
    """Two-sided (no sensor electrode), one-sided and mock Shinsei start-ups."""
    d = Driver(load_config("two_sided"))
    for k in range(300):
        d.command(command(t=0.01 * k, speed_setpoint=5.0 if k > 150 else 20.0))
        lines.append(line(*d.update(Feedback(t=0.01 * k, sensor_available=False, current_amplitude_a=0.2,
                                             current_amplitude_b=0.2, input_power=3.0))))
    Session(lines, cfg=load_config("one_sided"), plant=PlantDouble(k_hz=800.0, f_r_ref=29700.0)).run(4.0, command())
    Session(lines, cfg=load_config("mock_shinsei"), plant=PlantDouble(k_hz=800.0, f_r_ref=40300.0)).run(
        4.0, command(tracking_mode=TrackingMode.PHASE_LOCK))


SCENARIOS = {f.__name__: f for f in (amplitude_hold, speed_loops, pullouts, electrical, other_presets)}


def record(name):
    lines = []
    SCENARIOS[name](lines)
    return lines


def difference(got, want):
    """Where two record lines part, with some context."""
    i = next((k for k, (a, b) in enumerate(zip(got, want, strict=False)) if a != b), min(len(got), len(want)))
    return f"got ...{got[max(i - 80, 0):i + 40]}...\nwant ...{want[max(i - 80, 0):i + 40]}..."


def crc(lines):
    return np.array([zlib.crc32(s.encode()) for s in lines], dtype="<u4")


def write():
    data = {"applied_fields": APPLIED_FIELDS, "status_fields": STATUS_FIELDS, "sparse": SPARSE, "scenarios": {}}
    for name in SCENARIOS:
        lines = record(name)
        data["scenarios"][name] = {
            "n": len(lines), "crc32": base64.b64encode(crc(lines).tobytes()).decode(),
            "lines": {str(i): lines[i] for i in range(0, len(lines), SPARSE)} | {str(len(lines) - 1): lines[-1]},
        }
    GOLDEN.parent.mkdir(exist_ok=True)
    GOLDEN.write_bytes(gzip.compress(json.dumps(data, indent=0).encode(), mtime=0))
    print(f"{GOLDEN}: {GOLDEN.stat().st_size / 1024:.0f} kB, lines: "
          + ", ".join(f"{k} {v['n']}" for k, v in data["scenarios"].items()))


@pytest.fixture(scope="module")
def golden():
    data = json.loads(gzip.decompress(GOLDEN.read_bytes()))
    assert tuple(data["applied_fields"]) == APPLIED_FIELDS and tuple(data["status_fields"]) == STATUS_FIELDS
    return data


@pytest.mark.parametrize("name", SCENARIOS)
def test_outputs_are_the_recorded_ones_bit_for_bit(golden, name):
    expected = golden["scenarios"][name]
    lines = record(name)
    want = np.frombuffer(base64.b64decode(expected["crc32"]), dtype="<u4")
    got = crc(lines)
    for i, text in expected["lines"].items():  # the full lines first: they show what differs
        assert lines[int(i)] == text, f"{name}: line {i} differs:\n{difference(lines[int(i)], text)}"
    assert len(lines) == expected["n"]
    differ = np.flatnonzero(got != want)
    assert differ.size == 0, f"{name}: {differ.size} lines differ, the first is line {differ[0]}: {lines[differ[0]]}"


if __name__ == "__main__":
    if sys.argv[1:] != ["--write"]:
        sys.exit(f"usage: {sys.argv[0]} --write   (regenerates {GOLDEN.name})")
    write()
