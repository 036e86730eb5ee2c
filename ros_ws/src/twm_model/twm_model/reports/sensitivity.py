"""Sensitivity of the performance to every dimension the thesis does not give (structure.dimensions).

For each stator family, at its calibration row (reports.calibration) on the calibrated geometry: the change
of no-load speed, stall torque and peak efficiency per unit change of each named dimension, by central
differences of ±5 % (at least ±0.05 mm), on the ideal-wave model (the branch a driver reaches). Two columns
per dimension: the dimension alone, and with the stator's C and f_R-R re-fitted (the piezo inner radius and
the ring/plate thickness follow, as they do whenever the geometry is re-derived; not for those two, nor for
the rotor's dimensions, which leave both alone).
"""

from __future__ import annotations

import copy
from dataclasses import dataclass

import numpy as np

from ..physics.drive import Drive
from ..physics.steady_state import curves
from ..physics.structure import presets as P
from ..physics.structure.dimensions import REFIT, layout, unknown_dimensions
from ..physics.structure.motor import build_motor
from . import fit_geometry as fg
from .calibration import FAMILIES

RPM = 60.0 / (2.0 * np.pi)
NCM = 100.0
STEP = 0.05
MIN_STEP = 0.05e-3


@dataclass(frozen=True)
class Row:
    """Sensitivity of one dimension: name, basis, value [m], and d(metric)/d(dimension) per mm for no-load
    speed [rpm/mm], stall torque [N cm/mm], peak efficiency [points/mm], alone and re-fitted (None where the
    re-fit does not apply or a side did not solve)."""

    family: str
    name: str
    basis: str
    value: float
    alone: tuple | None
    refitted: tuple | None


def _metrics(data, family):
    motor, rotor, volt, freq, _ = family.row
    preset = P.parse_preset(copy.deepcopy(data), motor, rotor=rotor, track="a_priori")
    found = curves.speed_torque_curves(build_motor(preset, drive_voltage=volt), Drive.symmetric(volt, freq))
    if not found:
        return None
    c = found[0]
    return np.array([c.no_load_speed * RPM, c.stall_torque * NCM, 100.0 * c.peak_efficiency])


def _derivative(data, family, dim, refit):
    value = dim.get(data)
    step = max(STEP * value, MIN_STEP)
    sides = []
    for sign in (-1.0, 1.0):
        trial = copy.deepcopy(data)
        dim.set(trial, value + sign * step)
        if refit:
            fg.refit_constraints(trial, family.members[0])
        sides.append(_metrics(trial, family))
    if any(s is None for s in sides):
        return None
    return tuple((sides[1] - sides[0]) / (2.0 * step * 1e3))


def family_rows(family, verbose=False) -> list[Row]:
    """The sensitivity rows of one family (calibrated geometry of its fitted member)."""
    name = family.members[0]
    raw = fg.raw(name)
    data = P.calibrated_mapping(raw, name) if raw.get("calibration") is not None else copy.deepcopy(raw)
    rows = []
    for dim in unknown_dimensions(data):
        alone = _derivative(data, family, dim, False)
        stator_only = not dim.name.startswith("rotor_")  # a rotor dimension leaves C and f_R-R of the stator alone
        refitted = _derivative(data, family, dim, True) if stator_only and dim.name not in REFIT[layout(data)] else None
        rows.append(Row(family.name, dim.name, dim.basis, dim.get(data), alone, refitted))
        if verbose:
            print(f"  {family.name} {dim.name}: {alone} / {refitted}", flush=True)
    return rows


def table(verbose=False) -> list[Row]:
    """Sensitivity rows of every family."""
    return [r for family in FAMILIES for r in family_rows(family, verbose)]


def markdown(rows: list[Row]) -> list[str]:
    """The sensitivity table as Markdown lines."""

    def cells(d):
        if d is None:
            return "– | – | –"
        return " | ".join(f"{x:+.1f}" for x in d)

    out = ["| family | dimension | basis | value (mm) | no-load speed (rpm/mm) | stall torque (N cm/mm) | "
           "peak efficiency (pt/mm) | re-fitted: speed | stall | efficiency |",
           "|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        out.append(f"| {r.family} | {r.name} | {r.basis} | {1e3 * r.value:.3f} | {cells(r.alone)} | "
                   f"{cells(r.refitted)} |")
    return out
