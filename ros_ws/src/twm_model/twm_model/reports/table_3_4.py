"""The model's stator admittance against Table 3.4 (f_r, Q_m, k_eff, C), with the measurement spread.

Each stator's arrays are read as the thesis read its traces (structure.admittance, motor.array_models) at
20 °C and low field, with the measured split and mode rotation and the measured damping, and compared row by
row. The spread each comparison allows is the measurements' own:

* f_r: the difference between the two measurement methods of the same mode (admittance, Table 3.4, against
  vibrometer, Table 3.5; the model's frequencies are the vibrometer's, 5.3.2), plus the half-power half-width
  f_r / 2Q_m within which a peak is located;
* Q_m: the larger of the arrays' range (USR60 red/white: 1205-1408) and the ~10 % by which admittance and
  vibrometer readings differ (3.2.2);
* k_eff: the bias-corrected target and tolerance of reports.fit_geometry (the rigid teeth of the model read
  k_eff low by an estimated b; spread of the free/clamped and one-/two-sided rows, mode rotation, Q_m);
* C: the range of the stator design's arrays, at least ±1 % (:func:`design_capacitances`: the one- and
  two-sided stators are one design whose four arrays span 25.0-27.8 nF per 18 sectors; the thesis leaves the
  two-sided arrays' 10 % difference unexplained).

The USR60's C and k_eff depend on NEPEC N-61 constants that are Table 3.6 supplier ratios (3.3.1, lower
confidence); they are reported, not expected to hold.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..physics.reference_data import stator_admittance
from ..physics.structure import admittance
from ..physics.structure.motor import array_models, read_array
from ..physics.structure.presets import load_preset
from .fit_geometry import keff_constraint

#: Table 3.5 (vibrometer, 20 °C) resonances [kHz] of each Table 3.4 stator row key: (low mode, high mode)
VIBROMETER_KHZ = {"usr60": (39.273, 39.278), "mock_shinsei_clamped": (40.031, 40.210),
                  "one_sided": (29.651, 29.828), "two_sided": (29.397, 29.569)}
Q_SPREAD = 0.10
C_SPREAD = 0.01
LOWER_CONFIDENCE = {"usr60": ("capacitance", "k_eff")}


@dataclass(frozen=True)
class Comparison:
    """One quantity of one Table 3.4 row: measured, the target the model is held to (the measured value but
    for k_eff: its tooth-stiffness-corrected target), model, allowed relative spread about the target."""

    stator: str
    array: str
    quantity: str
    measured: float
    target: float
    model: float
    spread: float

    @property
    def error(self) -> float:
        """Relative error against the target [-]."""
        return self.model / self.target - 1.0

    @property
    def raw_error(self) -> float:
        """Relative error against the measured value [-]."""
        return self.model / self.measured - 1.0

    @property
    def ok(self) -> bool:
        return abs(self.error) <= self.spread

    @property
    def expected(self) -> bool:
        """Whether the model is expected to hold this one (False: lower-confidence constants)."""
        return self.quantity not in LOWER_CONFIDENCE.get(self.stator, ())


def design_capacitances(p) -> list[float]:
    """Table 3.4 capacitances [nF] of every array of ``p``'s stator design, per the preset's active sectors: the
    mock's two rows for the Shinsei stator in PZT-4 (the USR60's own two for N-61), the four rows of the one- and
    two-sided stators (one design, 3.1.4; the one-sided arrays have 17 of 18 sectors active)."""
    if p.stator_modal.admittance in ("one_sided", "two_sided"):
        per = 17 if p.stator_modal.admittance == "one_sided" else 18
        return [r["capacitance_nf"] * per / (17 if r["stator"] == "one_sided" else 18) for r in stator_admittance()
                if r["stator"] in ("one_sided", "two_sided")]
    key = "usr60" if p.stator_modal.admittance == "usr60" else "mock_shinsei"
    return [r["capacitance_nf"] for r in stator_admittance() if r["stator"].startswith(key)]


def compare(name: str) -> list[Comparison]:
    """Every Table 3.4 comparison of preset ``name``'s stator (its calibrated, emulated geometry by default;
    ``name`` may also be a loaded Preset of another track)."""
    p = load_preset(name) if isinstance(name, str) else name
    key = p.stator_modal.admittance
    rows = [r for r in stator_admittance() if r["stator"] == key]
    models = array_models(p)
    j_read = read_array(models)
    dominant = [admittance.read(m, "dominant") for m in models]
    higher = admittance.read(models[j_read])
    # model arrays to table rows: the array whose dominant peak is the higher mode reads the row with the
    # higher f_r (a degenerate pair: in the table's order)
    order = np.argsort([d.f_r for d in dominant], kind="stable")
    table_order = np.argsort([r["f_r_khz"] for r in rows], kind="stable")
    match = {int(table_order[i]): int(order[i]) for i in range(2)}
    vib = VIBROMETER_KHZ[key]
    q_rows = [r["q_m"] for r in rows if r["q_m"]]
    q_spread = max(Q_SPREAD, (max(q_rows) - min(q_rows)) / (2 * np.mean(q_rows)))
    caps = design_capacitances(p)
    c_spread = max(C_SPREAD, (max(caps) - min(caps)) / (2 * np.mean(caps)))
    kc = keff_constraint(p)
    out = []
    for i, r in enumerate(rows):
        m = match[i]
        f_meas = 1e3 * r["f_r_khz"]
        f_vib = 1e3 * vib[int(np.argmin([abs(v * 1e3 - f_meas) for v in vib]))]
        f_spread = abs(f_meas / f_vib - 1.0) + 1.0 / (2.0 * (r["q_m"] or min(q_rows)))
        c_meas = 1e-9 * r["capacitance_nf"]
        out.append(Comparison(key, r["array"], "f_r", f_meas, f_meas, dominant[m].f_r, f_spread))
        out.append(Comparison(key, r["array"], "capacitance", c_meas, c_meas, models[m].static_capacitance, c_spread))
        if r["q_m"]:
            out.append(Comparison(key, r["array"], "q_m", r["q_m"], r["q_m"], higher.q_m, q_spread))
            # the model k_eff against the tooth-stiffness-corrected target (fit_geometry.keff_constraint)
            out.append(Comparison(key, r["array"], "k_eff", r["k_eff_pct"] / 100.0, kc["target"] / 100.0,
                                  higher.k_eff, kc["tol"]))
    return out


def plot(name: str, out_path, span: float = 0.012):
    """|Y|(f) of both arrays of ``name``'s stator around B0,N with Table 3.4's f_r and the anti-resonances its
    k_eff implies (f_a = f_r / sqrt(1 - k²)), to PNG."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    p = load_preset(name)
    key = p.stator_modal.admittance
    rows = [r for r in stator_admittance() if r["stator"] == key]
    models = array_models(p)
    f0 = float(np.mean(np.sqrt(models[0].lam.real)) / (2 * math.pi))
    f = np.linspace(f0 * (1 - span), f0 * (1 + span), 4001)
    fig, ax = plt.subplots(figsize=(8, 4.5))
    for j, (m, colour) in enumerate(zip(models, ("C0", "C1"), strict=True)):
        ax.semilogy(f / 1e3, 1e3 * np.abs(m.admittance(f)), color=colour, label=f"model array {'AB'[j]}")
    for r, colour in zip(rows, ("C2", "C3"), strict=False):
        ax.axvline(r["f_r_khz"], color=colour, ls="--", lw=1, label=f"Table 3.4 {r['array']} f_r")
        if r["k_eff_pct"]:
            fa = r["f_r_khz"] / math.sqrt(1 - (r["k_eff_pct"] / 100) ** 2)
            ax.axvline(fa, color=colour, ls=":", lw=1, label=f"Table 3.4 {r['array']} f_a (from k_eff)")
    ax.set(xlabel="frequency (kHz)", ylabel="|Y| (mS)",
           title=f"{name}: admittance of each array at 20 °C, low field (other array grounded)")
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(out_path, dpi=110)
    plt.close(fig)
