"""Rayleigh-Ritz plate (2.33), (2.57): closed-form check, convergence, mass normalisation, complex λ."""

import math

import numpy as np
import pytest
from scipy import special as sp
from scipy.linalg import eig
from scipy.optimize import brentq

from twm_model.physics.structure.cross_section import CrossSection, Layer, Segment
from twm_model.physics.structure.materials import IsotropicSolid
from twm_model.physics.structure.rayleigh_ritz import (
    assemble,
    mass_matrix,
    radial_shapes,
    solve_modes,
    stiffness_matrix,
)

A, B, H = 0.012, 0.030, 2.5e-3
E, NU, RHO, N = 100e9, 0.3, 8000.0, 9
MAT = IsotropicSolid("m", E, 1e12, NU, RHO)


def exact_annular_clamped_free(a, b, h, f_lo, f_hi):
    """Lowest root of the classical Kirchhoff annular plate clamped at r=a, free at r=b, harmonic N.

    w = Σ c_k Z_k(kr) cos Nθ with Z ∈ {J_N, Y_N, I_N, K_N}, k⁴ = ρhω²/D; BCs w = w' = 0 at a, and
    M_r = W'' + ν(W'/r − N²W/r²) = 0, V_r = (∇²W)' − (1 − ν)N²(rW' − W)/r³ = 0 at b (Leissa 1969, §2.2).
    """
    D = E * h**3 / (12 * (1 - NU**2))

    def det(f):
        k = (RHO * h * (2 * math.pi * f) ** 2 / D) ** 0.25
        fns = (sp.jvp, sp.yvp, sp.ivp, sp.kvp)
        cols = []
        for fn in fns:
            z = [k**d * fn(N, k * b, d) for d in range(4)]
            w, w1, w2, w3 = z
            r = b
            m = w2 + NU * (w1 / r - N**2 * w / r**2)
            lap_d = w3 + w2 / r - w1 / r**2 - N**2 * (w1 / r**2 - 2 * w / r**3)
            v = lap_d - (1 - NU) * N**2 * (w1 * r - w) / r**3
            col = np.array([fn(N, k * a, 0), k * fn(N, k * a, 1), m, v])
            cols.append(col / np.linalg.norm(col))
        return np.linalg.det(np.array(cols).T)

    fs = np.linspace(f_lo, f_hi, 300)
    d = [det(f) for f in fs]
    i = next(i for i in range(len(fs) - 1) if np.sign(d[i]) != np.sign(d[i + 1]))
    return brentq(det, fs[i], fs[i + 1], xtol=1e-9)


def uniform_plate():
    return CrossSection(
        segments=(Segment("p", A, B, (Layer("m", -H / 2, H / 2),)),),
        teeth=(),
        rr_inner=A,
        boundary="clamped-free",
        contact_z=H / 2,
        contact_r=(0.028, 0.030),
    )


def rr_frequency(n_w, n_in, rotary=False, section=None):
    asm = assemble(section or uniform_plate(), N, n_w, n_in, rotary)
    M = mass_matrix(asm, lambda m: RHO)
    K = stiffness_matrix(asm, lambda m: MAT.elastic()).real
    sol = solve_modes(K, M, 3)
    return math.sqrt(sol.omega2[0]) / (2 * math.pi), asm, sol, K, M


def test_uniform_annular_plate_against_closed_form():
    f_exact = exact_annular_clamped_free(A, B, H, 20e3, 70e3)
    f_rr, *_ = rr_frequency(30, 10)
    assert f_rr >= f_exact * (1 - 1e-9)  # Rayleigh-Ritz is an upper bound
    assert f_rr == pytest.approx(f_exact, rel=3e-3)


def test_convergence_with_number_of_shape_functions():
    fs = [rr_frequency(n, min(n, 10))[0] for n in (5, 10, 20, 30, 40)]
    assert all(x > y for x, y in zip(fs, fs[1:], strict=False))  # monotone from above
    steps = np.abs(np.diff(fs))
    assert steps[-1] < steps[0]
    assert abs(fs[-1] - fs[-2]) / fs[-1] < 1e-3


def test_rotary_inertia_lowers_frequency():
    assert rr_frequency(20, 8, rotary=True)[0] < rr_frequency(20, 8, rotary=False)[0]


def test_mass_normalisation_2_57_and_radial_shape():
    f, asm, sol, K, M = rr_frequency(30, 10, rotary=True)
    V = sol.vectors
    assert V.T @ M @ V == pytest.approx(np.eye(V.shape[1]), abs=1e-9)
    assert V.T @ K @ V == pytest.approx(np.diag(sol.omega2), rel=1e-9, abs=1e-9 * sol.omega2.max())
    # direct volume integral of ρ(u²+v²+w²) of mode c with Kirchhoff kinematics: 1
    r = np.linspace(A, B, 4001)
    W, U, Vv = radial_shapes(asm, V[:, 0], r)
    dW = np.gradient(W, r)
    z = np.linspace(-H / 2, H / 2, 201)
    per_z = [np.trapezoid(((U - zz * dW) ** 2 + (Vv + zz * N * W / r) ** 2 + W**2) * r, r) for zz in z]
    total = RHO * math.pi * np.trapezoid(per_z, z)  # ∫cos² = ∫sin² = π over θ
    assert total == pytest.approx(1.0, rel=2e-3)


def test_complex_rayleigh_quotient_matches_complex_eigenvalue():
    lossy = IsotropicSolid("m", E, 500.0, NU, RHO)
    asm = assemble(uniform_plate(), N, 20, 8)
    M = mass_matrix(asm, lambda m: RHO)
    Kc = stiffness_matrix(asm, lambda m: lossy.elastic())
    sol = solve_modes(Kc.real, M, 3)
    v = sol.vectors[:, 0]
    lam_rq = v @ Kc @ v
    w = eig(Kc, M, right=False)
    lam_ex = w[np.argmin(np.abs(w - lam_rq))]
    assert lam_rq.imag / lam_rq.real == pytest.approx(1 / 500, rel=1e-3)
    assert abs(lam_rq - lam_ex) / abs(lam_ex) < 1e-8


def test_radial_fin_stiffness_of_the_teeth_is_psd_and_stiffens():
    from twm_model.physics.structure.materials import get_material
    from twm_model.physics.structure.motor import _density, _elastic_of
    from twm_model.physics.structure.presets import load_preset
    from twm_model.physics.structure.rayleigh_ritz import radial_fin_stiffness

    sec = load_preset("mock_shinsei").stator_section
    asm = assemble(sec, 9)
    kf = radial_fin_stiffness(asm, lambda m: get_material(m).E)
    assert np.allclose(kf, kf.T) and np.linalg.eigvalsh(kf).min() > -1e-9 * np.abs(kf).max()
    M = mass_matrix(asm, _density)
    K = stiffness_matrix(asm, _elastic_of(150.0, 303.15, 2 * np.pi * 40e3, 313.15)).real
    f0 = np.sqrt(solve_modes(K, M, 1).omega2[0])
    f1 = np.sqrt(solve_modes(K + kf, M, 1).omega2[0])
    assert 1.0 < f1 / f0 < 1.05  # teeth are slit: their radial fins stiffen the ring only a little
    assert np.allclose(radial_fin_stiffness(asm, lambda m: get_material(m).E, 0.5), 0.5 * kf)
