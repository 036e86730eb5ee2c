"""build_motor against the thesis: Table 5.4 f_R-R (±3 %), rotor trends (Tables 3.2/3.3), capacitances
(Table 3.4), electrode orientation (phase_b = +π/2 gives the backward wave), mode rotation, sensor, (5.10) update, contract."""

import math

import numpy as np
import pytest

from twm_model.physics.reference_data import stator_admittance, table_5_4
from twm_model.physics.structure import admittance
from twm_model.physics.structure.motor import (
    array_models,
    build_motor,
    modal_quality_factor,
    quasistatic_capacitance,
    sensor_voltage,
)
from twm_model.physics.structure.presets import load_preset

ROWS = sorted(table_5_4().items())


@pytest.mark.parametrize(("key", "row"), ROWS, ids=[f"{m}-{c}" for (m, c), _ in ROWS])
def test_table_5_4_rayleigh_ritz_within_3_percent(key, row):
    motor, comp = key
    if comp == "stator":
        f = build_motor(motor).stator.f_rr
    else:
        f = build_motor(motor, rotor=comp.split("_")[1]).rotor.f_rr
    assert f / 1e3 == pytest.approx(row["f_rayleigh_ritz_khz"], rel=0.03)


@pytest.mark.parametrize("name", ["usr60", "one_sided", "two_sided"])
def test_rotor_frequency_rises_with_lip_height_as_fem(name):
    p = load_preset(name)
    keys = sorted((k for k in p.rotor_keys if k != "nom"), key=float)
    f = [build_motor(p, rotor=k).rotor.f_rr for k in keys]
    assert all(b > a for a, b in zip(f, f[1:], strict=False))
    fem = [p.with_rotor(k).rotor.f_fem for k in keys]
    for fr, ff in zip(f, fem, strict=True):
        if ff:
            assert 0.82 < ff / fr < 0.96  # RR above FEM as in Table 5.4 (Kirchhoff: no shear)


# tolerance achieved per stator (documented in the report): the USR60's N-61 permittivity from Table 3.6
# overestimates its measured capacitance (the thesis: the materials "are noticeably different")
CAP_TOL = {"mock_shinsei": 0.01, "one_sided": 0.03, "two_sided": 0.07, "usr60": 0.40}


@pytest.mark.parametrize("name", ["mock_shinsei", "one_sided", "two_sided", "usr60"])
def test_capacitance_against_table_3_4(name):
    ca, cb, info = quasistatic_capacitance(load_preset(name), drive_voltage=0.0, temperature=293.15)
    rows = [r for r in stator_admittance() if r["stator"].startswith(name)]
    assert rows
    for r in rows:
        c = ca.real * 1e9 if r["array"] in ("red", "front") else cb.real * 1e9
        assert c == pytest.approx(r["capacitance_nf"], rel=CAP_TOL[name]), r
    assert info["A"]["motional"].real > 0  # quasi-static > clamped
    assert ca.real >= info["A"]["clamped"].real


def test_one_sided_arrays_have_17_of_18_sectors():
    c1, _, i1 = quasistatic_capacitance(load_preset("one_sided"), 0.0)
    c2, _, i2 = quasistatic_capacitance(load_preset("two_sided"), 0.0)
    assert i1["A"]["clamped"].real / i2["A"]["clamped"].real == pytest.approx(17 / 18, rel=1e-9)
    # the motional part scales with Θ² (≈ (17/18)²), the clamped part with the area (17/18)
    assert (17 / 18) ** 2 < c1.real / c2.real < 17 / 18


@pytest.mark.parametrize("name", ["usr60", "mock_shinsei", "one_sided", "two_sided"])
def test_quadrature_drive_forces_the_backward_wave_and_ideal_theta_is_diagonal(name):
    m = build_motor(name)
    th = m.stator.theta
    assert abs(th[0, 1]) < 1e-6 * abs(th[0, 0]) and abs(th[1, 0]) < 1e-6 * abs(th[1, 1])
    assert th[0, 0].real > 0
    f = th @ np.array([1.0, 1.0j])  # V_B = i V_A: B leads A by 90°
    assert f / f[0] == pytest.approx(np.array([1.0, 1.0j]), abs=1e-6)
    # the response of the degenerate pair is then an ideal backward wave a- only (a± = (Z_c ± iZ_s)/2),
    # which turns the rotor toward +θ: phase_b = +π/2 means positive speed (DriveCommand)
    z = f / (m.stator.lam - (2 * math.pi * 40e3) ** 2)
    a_fwd, a_bwd = (z[0] + 1j * z[1]) / 2, (z[0] - 1j * z[1]) / 2
    assert abs(a_fwd) < 1e-6 * abs(a_bwd)


@pytest.mark.parametrize("name", ["mock_shinsei", "one_sided"])
def test_mode_rotation_populates_theta(name):
    m = build_motor(name, ideal=False)
    th = m.stator.theta
    assert np.all(np.abs(th) > 0.05 * np.abs(th).max())
    ideal = build_motor(name).stator.theta
    # a pure rotation of the pattern: Θ̃ of each array keeps its norm
    assert np.linalg.norm(th, axis=0) == pytest.approx(np.linalg.norm(ideal, axis=0), rel=1e-3)
    p = load_preset(name)
    ang = math.atan2(abs(th[1, 0]), abs(th[0, 0]))
    assert ang == pytest.approx(p.n_waves * p.stator_modal.mode_rotation, rel=0.05)


def test_update_5_10_and_nonideal_split():
    m = build_motor("mock_shinsei")
    assert np.sqrt(m.stator.lam.real) / (2 * math.pi) == pytest.approx([39960.0, 39960.0], rel=1e-6)
    assert m.stator.loss_factor == pytest.approx(1.0 / modal_quality_factor(load_preset("mock_shinsei")))
    material = build_motor("mock_shinsei", damping="material")  # the update keeps the material loss factor
    assert material.stator.loss_factor == pytest.approx(material.stator.lam_rr.imag / material.stator.lam_rr.real)
    mn = build_motor("mock_shinsei", ideal=False)
    fc, fs = np.sqrt(mn.stator.lam.real) / (2 * math.pi)
    assert fc - fs == pytest.approx(178.0, rel=1e-3) and (fc + fs) / 2 == pytest.approx(39960.0, rel=1e-6)
    assert np.sqrt(m.rotor.lam.real) / (2 * math.pi) == pytest.approx(52890.0, rel=1e-4)
    hot = build_motor("mock_shinsei", temperature=313.15)
    assert hot.stator.f_target[0] == pytest.approx(39960.0 * (1 - 4e-3))


def test_sensor_voltage_follows_local_wave_and_two_sided_has_none():
    m = build_motor("usr60")
    assert m.stator.theta_sensor is not None and m.stator.c_sensor.real > 0
    # sensor sliver centre (shinsei layout): 8π/N − π/(4N)
    n = m.n_waves
    th_c = 8 * math.pi / n - math.pi / (4 * n)
    rng = np.random.default_rng(0)
    ratios = []
    for _ in range(4):
        z = rng.normal(size=2) + 1j * rng.normal(size=2)
        w_local = z[0] * math.cos(n * th_c) + z[1] * math.sin(n * th_c)
        ratios.append(sensor_voltage(m.stator, z) / w_local)
    assert np.allclose(ratios, ratios[0], rtol=1e-3)  # V_sensor ∝ local w at the sensor: fixed phase
    assert abs(ratios[0].imag) < 0.05 * abs(ratios[0].real)
    two = build_motor("two_sided")
    assert two.stator.theta_sensor is None and two.stator.c_sensor is None
    assert sensor_voltage(two.stator, np.ones(2)) is None
    assert build_motor("one_sided").stator.theta_sensor is not None


def test_contract_surface_contact_and_rigid_body():
    m = build_motor("usr60", rotor="0.125", drive_voltage=150.0, temperature=303.15)
    assert m.n_waves == 9 and not m.two_sided
    assert m.stator.lam.shape == (2,) and m.rotor.lam.dtype == complex
    assert m.stator.theta.shape == (2, 2) and m.stator.cp.shape == (2,)
    r = np.linspace(m.contact.r_in, m.contact.r_out, 7)
    W, Vt = m.stator.surface(r)
    Wr, Vtr = m.rotor.surface(r)
    assert np.all(W > 0) and np.all(Wr > 0)
    assert m.stator.contact_z > 0 > m.rotor.contact_z
    _, _, V = m.stator.shapes(r)
    assert Vt == pytest.approx(V + m.stator.contact_z * 9 * W / r)
    kn, cn, kt, ct = m.contact.springs(2 * math.pi * 40e3)
    assert kn > 0 and cn > 0 and kt > 0 and ct > 0
    assert m.contact.preload == 160.0 and m.contact.mu == 0.14
    assert m.contact.thickness == pytest.approx(1.778e-4)
    assert 5e-3 < m.rotor_mass < 0.05 and 0 < m.rotor_inertia < 1e-4
    assert build_motor("usr60", rotor="nom").contact.mu == 0.152
    two = build_motor("two_sided")
    assert two.two_sided and two.rotor_inertia == pytest.approx(two.info["stator_inertia_kgm2"])
    with pytest.raises(AttributeError):
        m.stator.theta = None
    assert not m.stator.theta.flags.writeable


def test_drive_level_scales_coupling_and_capacitance():
    lo, hi = (
        build_motor("mock_shinsei", drive_voltage=100.0),
        build_motor("mock_shinsei", drive_voltage=200.0),
    )
    assert hi.stator.cp[0].real / lo.stator.cp[0].real == pytest.approx(1340 / 1260, rel=0.02)
    assert abs(hi.stator.theta[0, 0]) / abs(lo.stator.theta[0, 0]) == pytest.approx(108 / 107, rel=2e-3)
    assert hi.stator.lam == pytest.approx(lo.stator.lam, rel=1e-9)  # c^E independent of field


# --------------------------------------------------------------------------------------------------
# k_eff (Table 3.4) and the rotor's lip-dominated B0,9 mode (3.1.5), constraints of fit_geometry
# --------------------------------------------------------------------------------------------------
@pytest.mark.parametrize("name", ["mock_shinsei", "one_sided", "two_sided", "usr60"])
def test_keff_against_table_3_4_within_the_tooth_stiffness_tolerance(name):
    """The a-priori track's stators sit on the k_eff target they are fitted to (the calibrated track trades it
    for a no-load speed, reports.calibration)."""
    from twm_model.reports.fit_geometry import keff_constraint

    c = keff_constraint(load_preset(name, track="a_priori"))
    assert c["ok"], c
    assert 0.0 < c["tol"] < 0.12  # |b|/2 + spread + rotation: bounded, not a blank cheque
    if name != "usr60":  # the fitted stators sit on their bias-corrected targets
        assert c["model"] == pytest.approx(c["target"], rel=0.01)


def test_keff_definition_reduces_to_the_single_mode_formula_for_an_ideal_pair():
    from dataclasses import replace

    p = load_preset("mock_shinsei")
    ideal = replace(p, stator_modal=replace(p.stator_modal, delta_f=0.0, mode_rotation=0.0))
    a = array_models(ideal)[0]
    th, lam, c = a.theta[0].real, a.lam[0].real, a.backbone.real
    assert admittance.lossless_keff(a) == pytest.approx(math.sqrt(th**2 / (lam * c + th**2)), rel=1e-6)
    # a rotated, split pair: the array dominated by the higher mode is the one Table 3.4 reports
    ka, kb = (admittance.lossless_keff(m) for m in array_models(p))
    assert 0 < min(ka, kb) < max(ka, kb) < admittance.lossless_keff(a)


def test_neglected_tooth_stiffness_raises_the_mock_keff_and_barely_moves_the_symmetric():
    from twm_model.reports.fit_geometry import tooth_stiffness_bias

    mock = tooth_stiffness_bias(load_preset("mock_shinsei"), 39.742 / 38.975)
    sym = tooth_stiffness_bias(load_preset("one_sided"), 29.134 / 28.935)
    assert 0.0 < mock["df_pct"] <= 1.97 + 1e-6 and 0.0 < sym["df_pct"] <= 0.69 + 1e-3
    assert mock["b"] > 0.05  # the wide trapezoidal teeth over the piezo: radial stiffening helps coupling
    assert abs(sym["b"]) < 0.02  # blocky teeth outside the rings


@pytest.mark.parametrize("name", ["usr60", "mock_shinsei", "one_sided", "two_sided"])
def test_every_rotor_b09_mode_is_lip_dominated(name):
    from twm_model.reports.fit_geometry import flange_bulge, lip_flange_ratio

    p = load_preset(name)
    for k in p.rotor_keys:
        pr = p.with_rotor(k)
        assert flange_bulge(pr) <= 1.0 + 1e-3, k  # no flange maximum above the lip (3.1.5)
        assert lip_flange_ratio(pr) > 1.0, k


def test_rotor_flange_is_the_thinnest_lip_dominated_one():
    # fit_geometry's criterion: 0.1 mm thinner (lip width refitted to f_R-R) and the tallest rotor's flange bulges
    from twm_model.reports import fit_geometry as fg

    data = fg.raw("usr60")
    fl = fg.segment(data, "rotor", "outer_flange")["layers"][0]
    t_f = fl["z_top_m"] - fl["z_bottom_m"]
    fg.set_rotor_flange(data, t_f - fg.FLANGE_STEP)
    target = table_5_4()[("mock_shinsei", "rotor_0.125")]["f_rayleigh_ritz_khz"] * 1e3
    w = fg._fit_lip_width(data, "usr60", {"0.125": target})
    fg.set_rotor_lip_width(data, w)
    assert fg.flange_bulge(fg._parse(data, "usr60", rotor="0.135")) > 1.01
