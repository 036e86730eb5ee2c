"""Electrical admittance of a stator's electrode array around its B0,N pair, read as Table 3.4 was (3.2.1).

With the other array grounded, array j draws I = iω(C_j + Σ_m Θ̃_mj² / (λ_m − ω²)) V (2.61, 2.74, 2.65 without
contact): the backbone capacitance C_j — the clamped C_p plus the static flexibility of every shape-function
mode but the retained pair, so that at low frequency it is the quasi-static capacitance the thesis read off
the backbone slope — and a pole-zero pair per mode. The thesis read each trace (HP 4194A, 0.1 V_rms, 20 °C):
f_r at the maximum of |Y|, f_a at the following minimum, Q_m = f_a² / (2π f_r Z_r C (f_a² − f_r²)) (3.2)
with Z_r = 1/|Y(f_r)|, and k_eff² = (f_a² − f_r²) / f_a² (3.3), both "only for the higher frequency mode in
cases plagued with mode splitting". :func:`~.motor.array_models` builds the models of a preset's arrays.
"""

import math
from dataclasses import dataclass

import numpy as np
from scipy.optimize import brentq, minimize_scalar

#: Temperature [K] and drive level [V peak] of the Table 3.4 measurements (20 °C; 0.1 V_rms: the low-field
#: limit of the materials).
T_TABLE_3_4 = 293.15
LOW_FIELD = 0.0


@dataclass(frozen=True)
class Reading:
    """What the thesis read off one admittance trace.

    Attributes
    ----------
    f_r, f_a : float
        Resonance (max |Y|) and the following anti-resonance (min |Y|) of the mode read [Hz].
    q_m : float
        Mechanical quality factor (3.2) [-].
    k_eff : float
        Effective coupling coefficient (3.3) [-].
    capacitance : float
        Low-frequency (quasi-static) capacitance C [F], the C of (3.2).
    """

    f_r: float
    f_a: float
    q_m: float
    k_eff: float
    capacitance: float


@dataclass(frozen=True)
class ArrayModel:
    """The modal model one array sees: eigenvalues λ_m (2,) [rad²/s²], couplings Θ̃_mj (2,) [N/V kg^-½] and
    the backbone capacitance [F, complex]."""

    lam: np.ndarray
    theta: np.ndarray
    backbone: complex

    @property
    def static_capacitance(self) -> float:
        """Low-frequency capacitance [F]: the backbone plus the pair's static flexibility, C_p + ΘᵀK⁻¹Θ."""
        return float(self.backbone.real + np.sum(self.theta.real**2 / self.lam.real))

    def admittance(self, frequency):
        """Y(f) [S] at drive frequencies ``frequency`` [Hz] (array-like)."""
        f = np.asarray(frequency, float)
        w2 = (2.0 * np.pi * f[..., None]) ** 2
        return 2j * np.pi * f * (self.backbone + np.sum(self.theta**2 / (self.lam - w2), axis=-1))


def _extremum(model, lo, hi, sign, points=801):
    grid = np.linspace(lo, hi, points)
    i = int(np.argmax(sign * np.abs(model.admittance(grid))))
    a, b = grid[max(i - 1, 0)], grid[min(i + 1, points - 1)]
    res = minimize_scalar(lambda f: -sign * float(np.abs(model.admittance(f))), bounds=(a, b), method="bounded",
                          options={"xatol": 1e-5})
    return float(res.x)


def read(model: ArrayModel, mode: str = "higher") -> Reading:
    """Read one trace as the thesis did. ``mode``: "higher" (the higher mode of the pair, where Q_m and k_eff
    were read) or "dominant" (the larger |Y| peak of the pair, the f_r Table 3.4 lists for every array)."""
    lam = model.lam.real
    q = float(np.mean(lam / model.lam.imag))
    f_modes = np.sqrt(lam) / (2.0 * np.pi)
    top, low = float(f_modes.max()), float(f_modes.min())
    lo, hi = (0.5 * (low + top) if top > low * (1 + 1e-9) else top * (1 - 2.0 / q)), top * (1 + 2.0 / q)
    if mode == "dominant":
        lo = low * (1 - 2.0 / q)
    elif mode != "higher":
        raise ValueError(f"mode must be 'higher' or 'dominant', got {mode!r}")
    f_r = _extremum(model, lo, hi, 1.0)
    f_a = _extremum(model, f_r, f_r * 1.05, -1.0, 5001)
    z_r = 1.0 / float(np.abs(model.admittance(f_r)))
    c = model.static_capacitance
    q_m = f_a**2 / (2.0 * np.pi * f_r * z_r * c * (f_a**2 - f_r**2))
    return Reading(f_r, f_a, q_m, math.sqrt(max(f_a**2 - f_r**2, 0.0) / f_a**2), c)


def lossless_keff(model: ArrayModel) -> float:
    """k_eff by its definition (f_p² − f_s²)/f_p² on the lossless poles and zeros of the higher mode [-]; 0
    when this array does not excite that mode."""
    lam = model.lam.real
    top = float(lam.max())
    a = model.theta.real**2

    def g(x):
        return model.backbone.real + float(np.sum(a / (lam - x)))

    lo = top * (1.0 + 1e-12)
    if g(lo) >= 0.0:
        return 0.0
    return math.sqrt(1.0 - top / brentq(g, lo, 2.0 * top, xtol=1e-10 * top))
