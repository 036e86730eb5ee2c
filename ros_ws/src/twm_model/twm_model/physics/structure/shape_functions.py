"""Assumed radial shape functions of the Rayleigh-Ritz model (thesis 5.1.1, (5.1)-(5.8)).

Out-of-plane functions ψ_w(ξ) on the normalised radius ξ = (r − a)/(b − a) (5.2):

* clamped-free beam functions (5.3)/(5.4) for the hub-clamped stator;
* for the free rotor the two rigid functions ψ = 1 and ψ = 1 − 2ξ followed by free-free beam functions
  (5.5)/(5.6).

The thesis's printed (5.3) and (5.5) have their trigonometric/hyperbolic sign patterns swapped between the
clamped-free and free-free cases (its (5.3) gives ψ(0) = 2, which is not clamped). The standard forms
[Pilkey 1994] are used here::

    clamped-free: ψ = cosh λξ − cos λξ − β (sinh λξ − sin λξ),  β = (cosh λ + cos λ)/(sinh λ + sin λ)
    free-free:    ψ = cosh λξ + cos λξ − β (sinh λξ + sin λξ),  β = (cosh λ − cos λ)/(sinh λ − sin λ)

with λ the exact roots of cos λ cosh λ = −1 (clamped-free) and cos λ cosh λ = 1 (free-free); the thesis's
tabulated λ and its (2i ∓ 1)π/2 asymptotes agree with these to < 1e-6.

Numerical stability: for λ up to ~95, cosh λξ − β sinh λξ is a difference of two numbers ~e^95 whose
result is O(1). It is evaluated as ``A e^{λ(ξ−1)} + ½(1+β) e^{−λξ}`` with ``A = ½(1−β)e^λ`` computed
analytically (1 − β is formed from its closed form, never by subtraction), so every term is bounded.

In-plane functions follow (5.7)/(5.8): u-functions ∝ ∂ψ_w/∂r and v-functions ∝ ψ_w/r. Every function is
unit normalised (max |ψ| = 1 on the domain), as in the thesis.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np
from scipy.optimize import brentq


def _root(kind: str, i: int) -> float:
    """i-th (1-based) root λ of the beam characteristic equation."""
    if kind == "cf":
        # cos λ cosh λ = −1  <=>  cos λ + sech λ = 0; root near (2i − 1)π/2
        g = lambda x: np.cos(x) + 1.0 / np.cosh(x)  # noqa: E731
        guess = (2 * i - 1) * np.pi / 2
    else:
        # cos λ cosh λ = 1  <=>  cos λ − sech λ = 0; root near (2i + 1)π/2
        g = lambda x: np.cos(x) - 1.0 / np.cosh(x)  # noqa: E731
        guess = (2 * i + 1) * np.pi / 2
    return brentq(g, guess - 0.6, guess + 0.6, xtol=1e-14)


@lru_cache(maxsize=8)
def beam_roots(kind: str, n: int) -> tuple[float, ...]:
    """First ``n`` eigenvalue parameters λ_i of a clamped-free (``"cf"``) or free-free (``"ff"``) beam."""
    if kind not in ("cf", "ff"):
        raise ValueError(f"kind must be 'cf' or 'ff', got {kind!r}")
    return tuple(_root(kind, i) for i in range(1, n + 1))


def _beam(kind: str, lam: float, xi: np.ndarray, deriv: int) -> np.ndarray:
    """Stable evaluation of a beam function (or its ``deriv``-th derivative in ξ, 0..2)."""
    em = np.exp(-lam)
    s, c = np.sin(lam), np.cos(lam)
    if kind == "cf":
        # β = (cosh λ + cos λ)/(sinh λ + sin λ); 1 − β = (sin λ − cos λ − e^{−λ})/(sinh λ + sin λ)
        den = 1.0 - em * em + 2.0 * s * em  # 2 e^{−λ}(sinh λ + sin λ)
        beta = (1.0 + em * em + 2.0 * c * em) / den
        a_half = (s - c - em) / den  # ½(1 − β) e^{λ}
        trig_c, trig_s = -1.0, -1.0  # ψ = [cosh − β sinh] − cos + β sin
    else:
        # β = (cosh λ − cos λ)/(sinh λ − sin λ); 1 − β = (cos λ − sin λ − e^{−λ})/(sinh λ − sin λ)
        den = 1.0 - em * em - 2.0 * s * em
        beta = (1.0 + em * em - 2.0 * c * em) / den
        a_half = (c - s - em) / den
        trig_c, trig_s = 1.0, 1.0  # ψ = [cosh − β sinh] + cos − β sin
    x = lam * xi
    ep = np.exp(lam * (xi - 1.0))
    en = np.exp(-x)
    b_half = 0.5 * (1.0 + beta)
    cx, sx = np.cos(x), np.sin(x)
    # hyperbolic part H(ξ) = A e^{λ(ξ−1)} + B e^{−λξ}; trig part T(ξ) = trig_c cos x − trig_s β sin x
    if deriv == 0:
        hyp = a_half * ep + b_half * en
        trig = trig_c * cx - trig_s * beta * sx
    elif deriv == 1:
        hyp = lam * (a_half * ep - b_half * en)
        trig = lam * (-trig_c * sx - trig_s * beta * cx)
    elif deriv == 2:
        hyp = lam**2 * (a_half * ep + b_half * en)
        trig = lam**2 * (-trig_c * cx + trig_s * beta * sx)
    else:
        raise ValueError("deriv must be 0, 1 or 2")
    return hyp + trig


@dataclass(frozen=True)
class RadialBasis:
    """Radial shape functions of one body on [a, b] (5.1)-(5.8).

    Parameters
    ----------
    a, b : float
        Inner and outer radius of the Rayleigh-Ritz domain [m] (a = clamp radius for the stator).
    boundary : {"clamped-free", "free-free"}
        Geometric boundary conditions (clamped at r = a for the stator; free rotor with rigid functions).
    n_w, n_inplane : int
        Number of out-of-plane functions and of in-plane u- and v-functions (thesis: 30 and 10).
    """

    a: float
    b: float
    boundary: str
    n_w: int = 30
    n_inplane: int = 10

    def __post_init__(self):
        if not (0.0 < self.a < self.b):
            raise ValueError(f"need 0 < a < b, got a={self.a}, b={self.b}")
        if self.boundary not in ("clamped-free", "free-free"):
            raise ValueError(f"boundary must be 'clamped-free' or 'free-free', got {self.boundary!r}")
        if self.n_w < 2 or self.n_inplane < 1 or self.n_inplane > self.n_w:
            raise ValueError("need n_w >= 2 and 1 <= n_inplane <= n_w")

    # -- out-of-plane ψ_w -------------------------------------------------------------------------
    def _raw_w(self, xi: np.ndarray, deriv: int) -> np.ndarray:
        """Un-normalised ψ_w and ξ-derivatives, shape (n_w, len(xi))."""
        xi = np.asarray(xi, dtype=float)
        out = np.empty((self.n_w, xi.size))
        if self.boundary == "clamped-free":
            for i, lam in enumerate(beam_roots("cf", self.n_w)):
                out[i] = _beam("cf", lam, xi, deriv)
        else:
            out[0] = 1.0 if deriv == 0 else 0.0
            out[1] = (1.0 - 2.0 * xi) if deriv == 0 else (-2.0 if deriv == 1 else 0.0)
            for i, lam in enumerate(beam_roots("ff", self.n_w - 2)):
                out[i + 2] = _beam("ff", lam, xi, deriv)
        return out

    @property
    def _w_scale(self) -> np.ndarray:
        return _cached_scale(self, "w")

    def w(self, r: np.ndarray, deriv: int = 0) -> np.ndarray:
        """ψ_w^i(r) or its ``deriv``-th r-derivative, unit normalised; shape (n_w, len(r)) [1/m^deriv]."""
        xi = (np.asarray(r, dtype=float) - self.a) / (self.b - self.a)
        return self._raw_w(xi, deriv) / self._w_scale[:, None] / (self.b - self.a) ** deriv

    # -- in-plane (5.7)/(5.8) ----------------------------------------------------------------------
    @property
    def inplane_index(self) -> tuple[int, ...]:
        """Indices of the ψ_w whose derivatives seed the u-functions (skips ψ = 1 of the rotor)."""
        first = 1 if self.boundary == "free-free" else 0
        return tuple(range(first, first + self.n_inplane))

    def u(self, r: np.ndarray, deriv: int = 0) -> np.ndarray:
        """u-functions ∝ ∂ψ_w/∂r, unit normalised; shape (n_inplane, len(r))."""
        idx = list(self.inplane_index)
        d = self.w(r, deriv + 1)[idx]
        return d / _cached_scale(self, "u")[:, None]

    def v(self, r: np.ndarray, deriv: int = 0) -> np.ndarray:
        """v-functions ∝ ψ_w/r, unit normalised; shape (n_inplane, len(r))."""
        r = np.asarray(r, dtype=float)
        idx = list(range(self.n_inplane))
        psi = self.w(r, 0)[idx]
        if deriv == 0:
            val = psi / r
        elif deriv == 1:
            val = self.w(r, 1)[idx] / r - psi / r**2
        else:
            raise ValueError("deriv must be 0 or 1 for v-functions")
        return val / _cached_scale(self, "v")[:, None]

    @property
    def n_dof(self) -> int:
        """DOFs of one circumferential family (c or s): n_w + 2 n_inplane."""
        return self.n_w + 2 * self.n_inplane


@lru_cache(maxsize=64)
def _cached_scale(basis: RadialBasis, which: str) -> np.ndarray:
    """max |f| of each function family on a fine grid (unit normalisation)."""
    xi = np.linspace(0.0, 1.0, 4001)
    if which == "w":
        return np.max(np.abs(basis._raw_w(xi, 0)), axis=1)
    r = basis.a + xi * (basis.b - basis.a)
    if which == "u":
        d = basis.w(r, 1)[list(basis.inplane_index)]
        return np.max(np.abs(d), axis=1)
    psi = basis.w(r, 0)[: basis.n_inplane]
    return np.max(np.abs(psi / r), axis=1)
