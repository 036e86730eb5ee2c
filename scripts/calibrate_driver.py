#!/usr/bin/env python3
"""Factory calibration of the emulated driver on the motor model, written into the driver's settings file.

Plays the calibration rig a driver manufacturer would use, on the model the driver runs against (twm_model's
``MotorRuntime`` in this process, the model node's own logic): it drives the motor directly (both phases at
the working voltage, in quadrature), measures what the driver will later see (sensor-electrode amplitude
and phase) and what a dynamometer shows (speed, its inertia on the shaft), on a cold motor (ambient and forced
cooling air at the model's default ambient temperature, so that it stays there), and writes into
``twm_driver_emu/config/<preset>.yaml`` (the base section for the file's default rotor, the ``rotors:`` entry
for another):

* ``tracking.calibration_speed_rad_s`` / ``calibration_sensor_v``: the no-load speed against the sensor
  amplitude, at frequencies from ``frequency.start_hz`` down to the rotor's ``lowest_stable_hz`` (denser
  toward it, where the speed changes fast);
* ``tracking.calibration_phase_shift_rad``: the sensor phase shift from its start-frequency value at those
  speeds, over the part where it falls monotonically (it turns back near resonance), then held;
* ``tracking.rated_speed_rad_s``: the no-load speed at the rated frequency ``frequency.default_fixed_hz``;
* ``frequency.nominal_resonance_hz``: the pull-out (jump-down) frequency found by stepping further down, or
  without one in the band the stator's resonance, scaled to ``frequency.reference_temperature_c``.

Re-run it whenever the motor model changes (``tests/test_driver_calibration.py`` checks the open-loop speed
against the current model)::

    .venv/bin/python scripts/calibrate_driver.py                     # usr60: every rotor with a calibration
    .venv/bin/python scripts/calibrate_driver.py --rotor 0.115 --dry-run
"""

import argparse
import math
import pathlib
import re
import sys

import numpy as np
import yaml

from twm_driver_emu.driver import load_config
from twm_model.physics.drive import Drive
from twm_model.runtime import KELVIN, PARAMETERS, from_parameters

CONFIG_DIR = pathlib.Path(__file__).resolve().parents[1] / "ros_ws/src/twm_driver_emu/twm_driver_emu/config"
POINTS = 24  # frequencies of the speed table
#: The dynamometer's inertia on the bench's shaft [kg m^2] (about twice the USR60 rotor's), as a factory
#: rig couples one.
BENCH_INERTIA = 1e-5
SETTLE_S, AVERAGE_S = 1.0, 0.3  # hold at each point, and the part of it averaged [s]
TABLE_KEYS = ("tracking.calibration_speed_rad_s", "tracking.calibration_sensor_v",
              "tracking.calibration_phase_shift_rad", "tracking.rated_speed_rad_s", "frequency.nominal_resonance_hz")


class Rig:
    """The motor on the bench: a symmetric drive, and the means of speed and sensor phasor over a hold."""

    def __init__(self, preset, rotor, temperature):
        self.motor = from_parameters({"preset": preset, "rotor": rotor, "mode": "stepping",
                                      "ambient_temperature": temperature, "cooling": "forced_air",
                                      "cooling_air_temperature": temperature, "load_inertia": BENCH_INERTIA})
        self.sim = self.motor.sim

    def hold(self, voltage, frequency, seconds=SETTLE_S + AVERAGE_S, average=AVERAGE_S):
        """Drive at ``voltage`` [V peak] and ``frequency`` [Hz] for ``seconds``; (speed [rad/s], sensor amplitude
        [V], sensor phase [rad]) averaged over the last ``average`` seconds."""
        self.sim.set_drive(Drive.symmetric(voltage, frequency))
        periods = int(round(seconds * 1e9 / self.motor.period_ns))
        keep = max(1, int(round(average * 1e9 / self.motor.period_ns)))
        speeds, phasors = [], []
        for k in range(periods):
            self.sim.step(self.motor.steps_per_period)
            if k >= periods - keep:
                s = self.sim.snapshot()
                speeds.append(s.speed)
                phasors.append(s.terminals.sensor_amplitude * np.exp(1j * s.terminals.sensor_phase))
        mean = np.mean(phasors)
        return float(np.mean(speeds)), float(np.mean(np.abs(phasors))), float(np.angle(mean))


def measure(preset, rotor, temperature):
    """The calibration of ``rotor`` on a motor at ``temperature`` [degC]: {section.key: value}."""
    cfg = load_config(preset, rotor)
    f_start, f_low, f_rated = cfg.frequency.start_hz, cfg.lowest_stable_hz, cfg.frequency.default_fixed_hz
    voltage = cfg.output.voltage_peak
    if not f_low > 0.0:
        raise SystemExit(f"{preset} rotor {rotor}: no lowest_stable_hz in its settings, nothing to calibrate down to")
    rig = Rig(preset, rotor, temperature)
    rig.hold(voltage, f_start, seconds=2.0)
    _, _, phase0 = rig.hold(voltage, f_start, seconds=0.5)
    rows = []
    for x in np.linspace(1.0, 0.0, POINTS):
        f = f_low + (f_start - f_low) * x * x
        speed, amp, phase = rig.hold(voltage, f)
        shift = math.remainder(phase - phase0, 2.0 * math.pi)
        rows.append((f, speed, amp, shift))
        print(f"  f {f:8.1f} Hz  speed {speed:7.3f} rad/s  sensor {amp:7.2f} V  phase shift {shift:+.3f} rad",
              flush=True)
    rated, _, _ = rig.hold(voltage, f_rated)
    # the pull-out: keep going down from the lowest stable frequency until the sensor amplitude collapses;
    # without one down to the band's edge (the upper branch reaches the stator's own resonance), the stator's
    # resonance where the sweep started
    _, previous, _ = rig.hold(voltage, f_low)
    resonance = rig.sim.snapshot().stator_resonance
    jump, f = resonance, f_low
    while f > cfg.frequency.band_hz[0]:
        f -= 20.0
        _, amp, _ = rig.hold(voltage, f, seconds=0.3, average=0.05)
        if amp < 0.5 * previous:
            jump = f + 20.0
            break
        previous = amp
    print(f"  pull-out: {'at %.0f Hz' % jump if jump != resonance else 'none; stator resonance %.0f Hz' % jump}")
    scale = 1.0 + cfg.frequency.temp_coeff_per_k * (temperature - cfg.frequency.reference_temperature_c)
    by_speed = sorted(rows, key=lambda r: r[1])
    turn = int(np.argmin([r[3] for r in rows]))  # the phase shift turns back below here
    shifts, held = [0.0], 0.0
    for r in by_speed:
        if r[1] <= rows[turn][1] + 1e-12:
            held = min(held, r[3], 0.0)
        shifts.append(round(held, 3))
    return {
        "tracking.calibration_speed_rad_s": [0.0] + [round(r[1], 3) for r in by_speed],
        "tracking.calibration_sensor_v": [0.0] + [round(r[2], 3) for r in by_speed],
        "tracking.calibration_phase_shift_rad": shifts,
        "tracking.rated_speed_rad_s": round(rated, 3),
        "frequency.nominal_resonance_hz": round(jump / scale, 1),
    }


def _text(value):
    """A value as YAML flow text (negative zeros written as 0)."""
    return "[" + ", ".join(f"{v + 0.0:g}" for v in value) + "]" if isinstance(value, list) else f"{value + 0.0:g}"


def write(path, rotor, default_rotor, values, note):
    """Write ``values`` ({section.key: value}) into the settings file at ``path``: into the sections for the
    default rotor, into the rotor's ``rotors:`` entry otherwise (made a block if it is an inline mapping).
    Every other line, comments included, stays as it is; each written number is followed by ``note``."""
    lines = path.read_text().splitlines()
    if rotor == default_rotor:
        for key, value in values.items():
            section, name = key.split(".")
            start = lines.index(f"{section}:")
            end = next((i for i in range(start + 1, len(lines)) if re.match(r"\S", lines[i])), len(lines))
            at = next(i for i in range(start + 1, end) if re.match(rf"  {name}:", lines[i]))
            lines[at] = f"  {name}: {_text(value)}" + ("" if isinstance(value, list) else f"  # {note}")
    else:
        start = next(i for i, line in enumerate(lines) if re.match(rf'  "?{re.escape(rotor)}"?:', line))
        entry = re.match(r'(  "?[^:"]+"?:)\s*(\{.*\})?\s*(#.*)?$', lines[start])
        if entry and entry[2]:  # an inline mapping: make it a block
            inline = yaml.safe_load(entry[2]) or {}
            lines[start:start + 1] = [entry[1] + (f"  {entry[3]}" if entry[3] else "")] + [
                f"    {k}: {_text(v)}" for k, v in inline.items()]
        end = next((i for i in range(start + 1, len(lines)) if not lines[i].startswith("    ")), len(lines))
        for key, value in values.items():
            text = f"    {key}: {_text(value)}" + ("" if isinstance(value, list) else f"  # {note}")
            at = next((i for i in range(start + 1, end) if lines[i].startswith(f"    {key}:")), None)
            if at is None:
                lines.insert(end, text)
                end += 1
            else:
                lines[at] = text
    path.write_text("\n".join(lines) + "\n")


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--preset", default="usr60")
    ap.add_argument("--rotor", action="append", help="rotor to calibrate (repeat; default: the file's default "
                    "rotor and every rotor the file has a calibration for)")
    ap.add_argument("--temperature", type=float, default=PARAMETERS["ambient_temperature"][0],
                    help="ambient and cooling air [degC] (default: the model's default ambient: a cold motor)")
    ap.add_argument("--dry-run", action="store_true", help="print, do not write the settings file")
    a = ap.parse_args(argv)
    path = CONFIG_DIR / f"{a.preset}.yaml"
    data = yaml.safe_load(path.read_text())
    default_rotor = str(data["default_rotor"])
    rotors = a.rotor or [default_rotor] + [str(r) for r, v in (data.get("rotors") or {}).items()
                                           if str(r) != default_rotor and set(v or {}) & set(TABLE_KEYS)]
    note = f"model: scripts/calibrate_driver.py, {a.temperature:g} degC"
    for rotor in rotors:
        print(f"{a.preset} rotor {rotor}, cold motor at {a.temperature:g} degC ({a.temperature + KELVIN:.2f} K):")
        values = measure(a.preset, rotor, a.temperature)
        for key, value in values.items():
            print(f"  {key}: {_text(value)}")
        if not a.dry_run:
            write(path, rotor, default_rotor, values, note)
            load_config(a.preset, rotor)  # the file still loads and validates
            print(f"  written into {path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
