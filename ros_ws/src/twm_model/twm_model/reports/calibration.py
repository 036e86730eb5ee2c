"""The calibrated track: one geometric scalar per stator family, set from one designated row's no-load speed.

Within the Rayleigh-Ritz stator (rigid teeth, 5.3.1) the constraints of the a-priori track — Table 5.4 f_R-R,
Table 3.4 C and k_eff — leave the stator's modal mass at the contact, the dominant unknown of the loaded
wave, no freedom: k_eff and the no-load speed move together with the tooth mass. The calibrated track
trusts one measured no-load speed instead of k_eff for the tooth dimension and predicts everything else:

* Shinsei family (mock Shinsei and USR60: one stator geometry, 3.1.2): tooth height, from the mock's 0.125 in
  row (150 V_p, 41.9 kHz, 122 rpm);
* prototype family (one- and two-sided: one stator design, 3.1.4): tooth height, from the one-sided 0.170 in
  row at 150 V_p (31.2 kHz, 93 rpm).

At each trial value the piezo inner radius and the ring (plate) thickness are re-fitted to C and f_R-R
(:func:`~.fit_geometry.refit_constraints`); k_eff is then a check. The speed is the primary model's (the
non-ideal one: these stators split their modes) on the branch a driver reaches
(:func:`~..physics.steady_state.curves.no_load_starts`). Every other Table 4.1 row is held out.

``python -m twm_model.reports.calibration`` re-derives the ``calibration`` blocks of the preset files.
"""

from __future__ import annotations

import argparse
import copy
from dataclasses import dataclass

import numpy as np
from scipy.optimize import brentq

from ..physics.drive import Drive
from ..physics.steady_state import curves
from ..physics.structure import presets as P
from ..physics.structure.dimensions import dimension
from ..physics.structure.motor import build_motor
from . import fit_geometry as fg

RPM = 60.0 / (2.0 * np.pi)


@dataclass(frozen=True)
class Family:
    """A stator family, its members (the first is the one the stator is fitted on), its one scalar and the
    designated calibration row (motor, rotor key, drive voltage [V peak], drive frequency [Hz], measured
    no-load speed [rpm], Table 4.1)."""

    name: str
    members: tuple[str, ...]
    scalar: str
    row: tuple[str, str, float, float, float]
    bracket: tuple[float, float]

    @property
    def row_text(self) -> str:
        motor, rotor, volt, freq, rpm = self.row
        return f"{motor} {rotor} in, {volt:.0f} V_p, {freq / 1e3:.1f} kHz: no-load speed {rpm:.0f} rpm (Table 4.1)"


FAMILIES = (
    Family("shinsei", ("mock_shinsei", "usr60"), "tooth_height", ("mock_shinsei", "0.125", 150.0, 41.9e3, 122.0),
           (0.8e-3, 4.0e-3)),
    Family("prototype", ("one_sided", "two_sided"), "tooth_height", ("one_sided", "0.170", 150.0, 31.2e3, 93.0),
           (1.0e-3, 6.0e-3)),
)
MODEL = "nonideal"


def family_of(motor: str) -> Family:
    return next(f for f in FAMILIES if motor in f.members)


def trial(family: Family, value: float) -> tuple[dict, dict]:
    """The a-priori mapping of the family's fitted member with the scalar at ``value`` [m] and C, f_R-R re-fitted;
    returns (mapping, {dimension: value})."""
    name = family.members[0]
    data = copy.deepcopy(fg.raw(name))
    data.pop("calibration", None)
    dimension(data, family.scalar).set(data, value)
    refit = fg.refit_constraints(data, name)
    return data, refit


def row_speed(data: dict, family: Family) -> float:
    """No-load speed [rpm] of the calibration row on the mapping ``data`` (primary model, the driver's branch)."""
    motor, rotor, volt, freq, _ = family.row
    preset = P.parse_preset(copy.deepcopy(data), motor, rotor=rotor, track="a_priori")
    m = build_motor(preset, drive_voltage=volt, ideal=False)
    starts = curves.no_load_starts(m, Drive.symmetric(volt, freq), MODEL)
    return starts[0][0].motion(starts[0][1]) * RPM if starts else 0.0


def calibrate(family: Family, verbose=True, scan=6) -> dict:
    """The family's calibration block: the scalar reproducing the row's measured no-load speed, the re-fitted
    dimensions and the speed reached."""
    target = family.row[4]

    def error(value):
        data, _ = trial(family, value)
        speed = row_speed(data, family)
        if verbose:
            print(f"  {family.scalar} {value * 1e3:.4f} mm -> {speed:.1f} rpm", flush=True)
        return speed - target

    grid = np.linspace(*family.bracket, scan)
    values = [error(v) for v in grid]
    k = next(i for i in range(scan - 1) if values[i] * values[i + 1] <= 0.0)
    value = brentq(error, grid[k], grid[k + 1], xtol=1e-6)
    data, refit = trial(family, value)
    return {"dimension": family.scalar, "value_m": round(value, 7),
            "refit": {k: round(v, 7) for k, v in refit.items()}, "row": family.row_text,
            "speed_rpm": row_speed(data, family)}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m twm_model.reports.calibration", description=__doc__.split("\n")[0])
    ap.add_argument("--family", choices=[f.name for f in FAMILIES], action="append", help="only these families")
    args = ap.parse_args(argv)
    for family in FAMILIES:
        if args.family and family.name not in args.family:
            continue
        print(f"{family.name} family ({', '.join(family.members)}): {family.row_text}")
        block = calibrate(family)
        print(f"calibration block for {', '.join(f + '.yaml' for f in family.members)} "
              f"(reaches {block.pop('speed_rpm'):.2f} rpm):")
        print(f"  dimension: {block['dimension']}\n  value_m: {block['value_m']}\n  refit: {block['refit']}\n"
              f"  row: \"{block['row']}\"")
    return 0


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
