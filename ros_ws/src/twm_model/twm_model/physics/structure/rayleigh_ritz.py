"""Rayleigh-Ritz matrices of an annular Kirchhoff laminated plate (thesis 2.2.1, 2.2.4, 5.1.1).

Degrees of freedom of one circumferential family (mode c: w, u ∝ cos Nθ, v ∝ sin Nθ), ordered
``[p_w (n_w) | p_u (n_inplane) | p_v (n_inplane)]``; the s family (w, u ∝ sin Nθ, v ∝ −cos Nθ) has the same
matrices (axisymmetric body), so only one family is assembled.

* Kinematics (2.16), strains (2.19)/(2.20): S = S0 + zκ with, for mode c,
  S0 = [μ' , μ/r + Nν/r , −Nμ/r + ν' − ν/r]·p and κ = [−ψ'', −ψ'/r + N²ψ/r², 2N(ψ'/r − ψ/r²)]·p_w
  (rows 1, 2 ∝ cos Nθ, row 6 ∝ sin Nθ).
* M, K (2.33)/(2.36): the θ-integrals of cos², sin² are π (exact); the z-integrals are analytic
  (layer moments h0, h1, h2 of z⁰, z¹, z²); the r-integrals use composite Gauss–Legendre quadrature on
  sub-intervals no longer than 1/40 of the domain (8 points each) between all geometric breakpoints, instead
  of the thesis's Romberg scheme: exact-enough (converged to < 1e-9 relative on the eigenvalue) and faster.
* Θ, C_p (2.34) with E3 = −f v φ/t_p (2.28), e = d c^E (2.12): the θ-integrals ∫φ cos Nθ, ∫φ sin Nθ over
  the electrode sectors are analytic (cross_section.sector_integrals).
* K is linear in each material's (c11, c12) and M in its density, so per-material unit matrices are
  cached per geometry; drive-level and temperature changes only re-weight them.
* Eigen-reduction (2.56)–(2.61): the real (storage) problem K'v = ω²Mv gives real, mass-normalised mode
  shapes (vᵀMv = 1); the complex eigenvalue of the retained B0,N mode is its Rayleigh quotient
  λ = vᵀKv with the complex K (first-order in the loss factors, which are ≤ 1e-2 in energy here; the exact
  complex eigenvalue differs by O(η²), checked in the tests).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np
from scipy.linalg import eigh

from .cross_section import CrossSection, sector_integrals
from .shape_functions import RadialBasis

_P1 = np.array([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 0.5]])
_P2 = np.array([[0.0, 1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, -0.5]])


def quadrature(breaks: np.ndarray, span: float, max_frac: float = 1.0 / 40.0, order: int = 8):
    """Composite Gauss–Legendre nodes/weights over [breaks[0], breaks[-1]] respecting the breakpoints."""
    x, w = np.polynomial.legendre.leggauss(order)
    nodes, weights = [], []
    for a, b in zip(breaks[:-1], breaks[1:], strict=True):
        if b - a <= 1e-15:
            continue
        m = max(1, int(np.ceil((b - a) / (max_frac * span))))
        edges = np.linspace(a, b, m + 1)
        for lo, hi in zip(edges[:-1], edges[1:], strict=True):
            nodes.append(0.5 * (hi - lo) * x + 0.5 * (hi + lo))
            weights.append(0.5 * (hi - lo) * w)
    return np.concatenate(nodes), np.concatenate(weights)


@dataclass(frozen=True)
class Operators:
    """Shape-function operators at the quadrature points (one family), shapes (3, n, q) / (n, q)."""

    r: np.ndarray
    wq: np.ndarray
    B0: np.ndarray  # membrane strain rows S1, S2, S6
    Bk: np.ndarray  # curvature rows
    U0: np.ndarray
    U1: np.ndarray
    V0: np.ndarray
    V1: np.ndarray
    W0: np.ndarray


def operators(basis: RadialBasis, n_waves: int, r: np.ndarray, wq: np.ndarray) -> Operators:
    n = n_waves
    nw, ni = basis.n_w, basis.n_inplane
    ndof = basis.n_dof
    q = r.size
    psi, dpsi, d2psi = basis.w(r, 0), basis.w(r, 1), basis.w(r, 2)
    mu, dmu = basis.u(r, 0), basis.u(r, 1)
    nu, dnu = basis.v(r, 0), basis.v(r, 1)
    B0 = np.zeros((3, ndof, q))
    Bk = np.zeros((3, ndof, q))
    sw, su, sv = slice(0, nw), slice(nw, nw + ni), slice(nw + ni, ndof)
    Bk[0, sw] = -d2psi
    Bk[1, sw] = -dpsi / r + n * n * psi / r**2
    Bk[2, sw] = 2.0 * n * (dpsi / r - psi / r**2)
    B0[0, su] = dmu
    B0[1, su] = mu / r
    B0[2, su] = -n * mu / r
    B0[1, sv] = n * nu / r
    B0[2, sv] = dnu - nu / r
    U0 = np.zeros((ndof, q))
    U1 = np.zeros((ndof, q))
    V0 = np.zeros((ndof, q))
    V1 = np.zeros((ndof, q))
    W0 = np.zeros((ndof, q))
    U0[su] = mu
    U1[sw] = -dpsi
    V0[sv] = nu
    V1[sw] = n * psi / r
    W0[sw] = psi
    return Operators(r, wq, B0, Bk, U0, U1, V0, V1, W0)


def _moments(zb, zt):
    return zt - zb, 0.5 * (zt**2 - zb**2), (zt**3 - zb**3) / 3.0


@dataclass(frozen=True)
class Assembly:
    """Geometry-only (material-independent) Rayleigh-Ritz matrices of one body, cached per geometry.

    mass[mat] : per-unit-density mass matrix;  stiff[mat] = (K1, K2): K = Σ c11 K1 + c12 K2;
    piezo[ring] = (G (n, q_p), r_p, t_p): Θ_c = −(f e31/t_p)·G @ ∫φ cos Nθ(r_p), likewise sin for mode s.
    """

    section: CrossSection
    basis: RadialBasis
    n_waves: int
    ops: Operators
    mass: dict
    stiff: dict
    piezo: dict


def assemble(
    section: CrossSection, n_waves: int, n_w: int = 30, n_inplane: int = 10, rotary_inertia: bool = True
) -> Assembly:
    """Geometry matrices of ``section`` (cached). ``rotary_inertia=False`` drops the z² kinetic terms
    (classical thin-plate inertia; only for comparison with closed forms)."""
    return _assemble_cached(section, n_waves, n_w, n_inplane, rotary_inertia)


def _sym_product(A: np.ndarray, B: np.ndarray, w: np.ndarray) -> np.ndarray:
    """Σ_q A[i,q] w[q] B[j,q]."""
    return (A * w) @ B.T


@lru_cache(maxsize=64)
def _assemble_cached(section: CrossSection, n_waves: int, n_w: int, n_inplane: int, rotary: bool) -> Assembly:
    basis = RadialBasis(section.rr_inner, section.rr_outer, section.boundary, n_w, n_inplane)
    span = basis.b - basis.a
    r, wq = quadrature(section.breakpoints(), span)
    ops = operators(basis, n_waves, r, wq)
    jac = np.pi * wq * r  # ∫cos² dθ = π, times r dr
    # per-material through-thickness moments h0, h1, h2 at every quadrature point
    mom_k: dict[str, np.ndarray] = {}  # strain-energy (layers only)
    mom_m: dict[str, np.ndarray] = {}  # kinetic (layers + teeth)
    piezo_g: dict[str, list] = {}
    for seg in section.segments:
        if seg.r_out <= section.rr_inner + 1e-15:
            continue  # rigid hub inside the clamp radius
        sel = ((r >= seg.r_in) & (r <= seg.r_out)).astype(float)
        if not sel.any():
            continue
        for lay in seg.layers:
            h = np.array(_moments(lay.z_bottom, lay.z_top))[:, None] * sel
            mom_k[lay.material] = mom_k.get(lay.material, 0.0) + h
            mom_m[lay.material] = mom_m.get(lay.material, 0.0) + h
            if lay.piezo_ring is not None:
                # ∫dz (S1 + S2) = h0 (B0_1 + B0_2) + h1 (Bk_1 + Bk_2), weighted by r dr (θ-integral separate)
                g = (h[0] * (ops.B0[0] + ops.B0[1]) + h[1] * (ops.Bk[0] + ops.Bk[1])) * (wq * r)
                piezo_g.setdefault(lay.piezo_ring, []).append((g, lay.thickness))
    for t in section.teeth:
        zl, zh = t.z_interval(r)
        h = np.array(_moments(zl, zh)) * t.fill(r)
        mom_m[t.material] = mom_m.get(t.material, 0.0) + h
    mass = {}
    for mat, h in mom_m.items():
        w0, w1, w2 = jac * h[0], jac * h[1], jac * h[2]
        M = (
            _sym_product(ops.U0, ops.U0, w0)
            + _sym_product(ops.V0, ops.V0, w0)
            + _sym_product(ops.W0, ops.W0, w0)
        )
        X = _sym_product(ops.U0, ops.U1, w1) + _sym_product(ops.V0, ops.V1, w1)
        M += X + X.T
        if rotary:
            M += _sym_product(ops.U1, ops.U1, w2) + _sym_product(ops.V1, ops.V1, w2)
        mass[mat] = M
    stiff = {}
    for mat, h in mom_k.items():
        out = []
        for P in (_P1, _P2):
            PB0 = np.einsum("ab,bjq->ajq", P, ops.B0)
            PBk = np.einsum("ab,bjq->ajq", P, ops.Bk)
            K = np.zeros((basis.n_dof, basis.n_dof))
            for a in range(3):
                K += _sym_product(ops.B0[a], PB0[a], jac * h[0])
                X = _sym_product(ops.B0[a], PBk[a], jac * h[1])
                K += X + X.T
                K += _sym_product(ops.Bk[a], PBk[a], jac * h[2])
            out.append(K)
        stiff[mat] = tuple(out)
    piezo = {}
    for ring, parts in piezo_g.items():
        tps = {round(tp, 12) for _, tp in parts}
        if len(tps) != 1:
            raise ValueError(f"piezo ring {ring!r}: all its layers must have one thickness")
        G = sum(g for g, _ in parts)
        piezo[ring] = (G, parts[0][1])
    return Assembly(section, basis, n_waves, ops, mass, stiff, piezo)


def radial_fin_stiffness(asm: Assembly, modulus_of, scale: float = 1.0) -> np.ndarray:
    """Diagnostic only (never used by ``build_motor``): stiffness the teeth would add as radial fins.

    The model treats the teeth as rigid mass (5.3.1). Circumferentially slit teeth keep their radial bending
    stiffness, so the upper bound of what that neglect leaves out is the uniaxial radial strain energy
    ½∫ scale·E·fill·S1² dV of the tooth volume, S1 = μ' − zψ'' (2.19). ``modulus_of(material) -> E'`` [Pa].
    """
    ops, r = asm.ops, asm.ops.r
    jac = np.pi * ops.wq * r
    K = np.zeros((asm.basis.n_dof, asm.basis.n_dof))
    A, B = ops.B0[0], ops.Bk[0]
    for t in asm.section.teeth:
        zl, zh = t.z_interval(r)
        h0, h1, h2 = (np.asarray(m) * t.fill(r) for m in _moments(zl, zh))
        e = scale * modulus_of(t.material)
        X = _sym_product(A, B, jac * h1)
        K += e * (_sym_product(A, A, jac * h0) + X + X.T + _sym_product(B, B, jac * h2))
    return K


def mass_matrix(asm: Assembly, density_of) -> np.ndarray:
    return sum(density_of(m) * M for m, M in asm.mass.items())


def stiffness_by_material(asm: Assembly, elastic_of) -> dict[str, np.ndarray]:
    """Each material's share c11 K1 + c12 K2 of K, ``elastic_of(material) -> ElasticConstants`` (complex)."""
    out = {}
    for m, (k1, k2) in asm.stiff.items():
        el = elastic_of(m)
        out[m] = el.c11 * k1 + el.c12 * k2
    return out


def stiffness_matrix(asm: Assembly, elastic_of) -> np.ndarray:
    """K = Σ_mat c11 K1 + c12 K2 with ``elastic_of(material) -> ElasticConstants`` (complex)."""
    return sum(stiffness_by_material(asm, elastic_of).values())


def coupling(asm: Assembly, ring: str, sectors, field_sign: int, e31: complex, shift: float = 0.0):
    """Θ columns (c- and s-family) of one set of sectors on ``ring`` and its electrode area.

    Returns (theta_c (n,), theta_s (n,), area [m²]). Θ = ∫ N_Sᵀ eᵀ N_E dV (2.34) with N_E = −f φ/t_p.
    """
    G, tp = asm.piezo[ring]
    r = asm.ops.r
    lay = asm.section.electrodes
    ic, is_, length = sector_integrals(sectors, asm.n_waves, r, lay.etch_width, shift)
    # electroded radial extent = piezo layer extent: G is zero outside it; area from the same quadrature
    inside = np.abs(G).sum(axis=0) > 0
    area = float(np.sum(asm.ops.wq * r * length * inside))
    fac = -field_sign * e31 / tp
    return fac * (G @ ic), fac * (G @ is_), area


def ring_area_mask(asm: Assembly, ring: str) -> np.ndarray:
    G, _ = asm.piezo[ring]
    return np.abs(G).sum(axis=0) > 0


@dataclass(frozen=True)
class ModalSolution:
    """Real eigen-solution of one family: eigenvalues ω² [rad²/s²] and mass-normalised vectors (columns)."""

    omega2: np.ndarray
    vectors: np.ndarray


def solve_modes(K_real: np.ndarray, M: np.ndarray, n_modes: int = 10) -> ModalSolution:
    w2, V = eigh(K_real, M, subset_by_index=[0, min(n_modes, M.shape[0]) - 1])
    return ModalSolution(w2, V)


def radial_shapes(asm: Assembly, vec: np.ndarray, r: np.ndarray):
    """(W, U, V) mid-plane radial functions of mode c for eigenvector ``vec`` at radii r."""
    b = asm.basis
    nw, ni = b.n_w, b.n_inplane
    W = vec[:nw] @ b.w(r, 0)
    U = vec[nw : nw + ni] @ b.u(r, 0)
    V = vec[nw + ni :] @ b.v(r, 0)
    return W, U, V
