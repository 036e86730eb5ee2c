"""Materials (2.7)-(2.12), Table 5.1 drive-level interpolation, polymer (2.8) and shift factors (3.3.3)."""

import math

import numpy as np
import pytest

from twm_model.physics.structure.materials import (
    SHIFT_LOG_AT,
    SHIFT_T_C,
    TABLE_3_6,
    get_material,
    plane_stress_from_compliance,
    plane_stress_matrix,
)


def test_plane_stress_is_inverse_of_compliance_2_11():
    s11, s12 = 12.75e-12 * (1 - 1j / 580), -0.31 * 12.75e-12 * (1 - 1j / 580)
    c = plane_stress_matrix(*plane_stress_from_compliance(s11, s12))
    s = np.array([[s11, s12, 0], [s12, s11, 0], [0, 0, 2 * (s11 - s12)]])
    assert np.allclose(c @ s, np.eye(3), atol=1e-12)


def test_metal_reduces_to_E_over_one_minus_nu2():
    el = get_material("phosphor_bronze_544").elastic()
    assert el.c11.real == pytest.approx(103.5e9 / (1 - 0.33**2), rel=1e-5)
    assert el.c11.imag / el.c11.real == pytest.approx(1 / 3500, rel=1e-3)


def test_pzt4_table_5_1_points_and_extrapolation():
    pzt = get_material("pzt4")
    for v, eps, tan, d31, qp in [(100, 1260, 0.021, -107e-12, 135), (175, 1320, 0.029, -108e-12, 115)]:
        t = pzt.drive_table(v)
        assert t["eps_rel"] == pytest.approx(eps) and t["tan_delta"] == pytest.approx(tan)
        assert t["d31"] == pytest.approx(d31) and t["q_p"] == pytest.approx(qp)
    assert pzt.drive_table(125)["eps_rel"] == pytest.approx(1280)  # linear in V_p
    assert pzt.drive_table(0)["eps_rel"] == pytest.approx(1180)  # documented low-field limit
    assert pzt.drive_table(300) == pzt.drive_table(200)  # clamped above the table


def test_piezo_derived_constants_2_12():
    c = get_material("pzt4").constants(150.0)
    d = get_material("pzt4").drive_table(150.0)
    assert c.eps33T.real == pytest.approx(d["eps_rel"] * 8.8541878128e-12, rel=1e-9)
    assert c.d31.imag / c.d31.real == pytest.approx(-1 / d["q_p"], rel=1e-9)
    assert c.e31 == pytest.approx(c.d31 * (c.c11 + c.c12))
    assert c.eps33S == pytest.approx(c.eps33T - 2 * c.e31 * c.d31)
    assert 0.7 < (c.eps33S / c.eps33T).real < 0.8  # k_p^2 ~ 0.25


def test_nepec_n61_is_scaled_pzt4_table_3_6():
    n61, pzt = get_material("nepec_n61"), get_material("pzt4")
    assert n61.drive_table(150)["eps_rel"] == pytest.approx(1300 * 1400 / 1300)
    assert n61.s11E == pytest.approx(pzt.s11E * TABLE_3_6["s11E"][0] / TABLE_3_6["s11E"][1])
    assert "lower" in n61.confidence


def test_polymer_reference_point_is_table_5_3():
    p = get_material("ekonol_ptfe_20pct")
    E, G = p.moduli(2 * math.pi * 40e3, 313.15)
    assert E == pytest.approx(0.7e9 + 0.07e9j) and G == pytest.approx(0.26e9 + 0.033e9j)
    assert p.friction_coefficient == 0.14
    assert p.alpha == pytest.approx((1 / (1 - 2 * p.nu)) * (1 - p.nu) / (1 + p.nu))


def test_springs_2_8():
    p = get_material("ekonol_ptfe_20pct")
    w, t = 2 * math.pi * 40e3, 1.778e-4
    kn, cn, kt, ct = p.springs(w, t, 313.15)
    assert kn == pytest.approx(p.alpha * 0.7e9 / t) and cn == pytest.approx(p.alpha * 0.07e9 / (w * t))
    assert kt == pytest.approx(0.26e9 / t) and ct == pytest.approx(0.033e9 / (w * t))


def test_shift_factors_reproduced_and_polymer_stiffens_when_cold():
    p = get_material("ekonol_ptfe_20pct")
    for tc, la in zip(SHIFT_T_C, SHIFT_LOG_AT, strict=True):
        assert p.log_shift(tc + 273.15) == pytest.approx(la)
    # continuous WLF extrapolation outside 25-40 C
    assert p.log_shift(313.15 + 1e-6) == pytest.approx(0.0, abs=1e-4)
    assert p.log_shift(298.15 - 1e-6) == pytest.approx(6.65, abs=1e-3)
    assert p.log_shift(318.15) < 0 < p.log_shift(293.15) - 6.65
    w = 2 * math.pi * 40e3
    g = [p.moduli(w, t)[1].real for t in (323.15, 313.15, 303.15, 298.15)]
    assert g == sorted(g)
    # constant loss tangent under the Kramers-Kronig power law
    E, G = p.moduli(2 * w, 313.15)
    assert G.imag / G.real == pytest.approx(0.033 / 0.26)
    assert abs(G) / abs(0.26e9 + 0.033e9j) == pytest.approx(2 ** ((2 / math.pi) * math.atan(0.033 / 0.26)))


def test_temperature_hooks_default_flat():
    b = get_material("phosphor_bronze_544")
    assert b.elastic(323.15) == b.elastic(303.15)
    pz = get_material("pzt4")
    assert pz.constants(150, 323.15) == pz.constants(150, 303.15)
