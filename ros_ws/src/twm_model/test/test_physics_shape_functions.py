"""Shape functions (5.3)-(5.8): roots, boundary conditions, stability for λ up to ~95, conditioning."""

import numpy as np
import pytest

from twm_model.physics.structure.shape_functions import RadialBasis, _beam, beam_roots


def test_roots_match_thesis_tables_5_4_5_6():
    assert beam_roots("cf", 5) == pytest.approx(
        [1.875104, 4.694091, 7.854757, 10.995541, 14.137168], abs=2e-6
    )
    assert beam_roots("ff", 5) == pytest.approx(
        [4.730041, 7.853205, 10.995608, 14.137166, 17.278760], abs=2e-6
    )
    # asymptotes used by the thesis for i > 5
    assert beam_roots("cf", 30)[-1] == pytest.approx((2 * 30 - 1) * np.pi / 2, abs=1e-9)
    assert beam_roots("ff", 30)[-1] == pytest.approx((2 * 30 + 1) * np.pi / 2, abs=1e-9)


@pytest.mark.parametrize("i", [0, 4, 29])
def test_clamped_free_boundary_conditions_and_stability(i):
    lam = beam_roots("cf", 30)[i]
    x = np.array([0.0, 1.0])
    f0, f1, f2 = (_beam("cf", lam, x, d) for d in range(3))
    assert f0[0] == pytest.approx(0.0, abs=1e-12) and f1[0] == pytest.approx(0.0, abs=1e-9)
    assert f2[1] / lam**2 == pytest.approx(0.0, abs=1e-9)  # free end: no moment
    assert abs(f0[1]) == pytest.approx(2.0, rel=1e-9)  # tip value ±2 of the standard form
    xi = np.linspace(0, 1, 5001)
    assert np.all(np.isfinite(_beam("cf", lam, xi, 2)))
    assert np.max(np.abs(_beam("cf", lam, xi, 0))) < 2.1


def test_free_free_has_free_ends():
    for lam in beam_roots("ff", 30)[::13]:
        f2 = _beam("ff", lam, np.array([0.0, 1.0]), 2)
        assert np.all(np.abs(f2) / lam**2 < 1e-9)


@pytest.mark.parametrize("kind", ["cf", "ff"])
def test_beam_functions_are_orthogonal(kind):
    x, w = np.polynomial.legendre.leggauss(400)
    xi = 0.5 * (x + 1)
    w = 0.5 * w
    F = np.array([_beam(kind, lam, xi, 0) for lam in beam_roots(kind, 30)])
    G = (F * w) @ F.T
    off = G - np.diag(np.diag(G))
    assert np.max(np.abs(off)) < 1e-8
    assert np.diag(G) == pytest.approx(1.0, rel=1e-8)


@pytest.mark.parametrize("boundary", ["clamped-free", "free-free"])
def test_basis_unit_normalised_and_well_conditioned(boundary):
    b = RadialBasis(0.01, 0.03, boundary)
    r = np.linspace(0.01, 0.03, 20001)
    for fam in (b.w(r), b.u(r), b.v(r)):
        assert np.max(np.abs(fam), axis=1) == pytest.approx(1.0, abs=1e-3)
    x, w = np.polynomial.legendre.leggauss(300)
    rq = 0.02 + 0.01 * x
    G = (b.w(rq) * w) @ b.w(rq).T
    assert np.linalg.cond(G) < 1e3
    if boundary == "free-free":
        assert np.allclose(b.w(r)[0], 1.0)  # rigid translation
        assert np.all(np.abs(b.u(r)).max(axis=1) > 0.5)  # no zero in-plane function from ψ = 1
