"""Reproducible estimation of the cross-section dimensions the thesis gives only as figures.

``python -m twm_model.reports.fit_geometry``          prints, per preset, every constraint and the value the
                                                      packaged YAML achieves (Table 5.4 f_R-R, Table 3.4 C and
                                                      k_eff, rotor trend vs Tables 3.2/3.3, rotor lip dominance,
                                                      masses) and the contact-relevant modal numbers;
``python -m twm_model.reports.fit_geometry --fit``    re-solves the fitted dimensions from the constraints
                                                      and prints the values to put in the YAML files.

These are the a-priori track's dimensions (the sections of the preset files); the calibrated track replaces
the tooth dimension's k_eff fit by one row's no-load speed (reports.calibration). structure.dimensions names
every dimension.

Fitted dimensions (all others are recorded judgements in the YAML files):

* USR60 / mock Shinsei stator (shared geometry, fitted on the mock because the thesis's constraints are
  for PZT-4, the characterised ceramic): piezo-ring (= thick ring = tooth base) inner radius from the Table 3.4
  capacitance, ring thickness from the Table 5.4 f_R-R, tooth height (the tooth mass) from the Table 3.4
  k_eff (target and tolerance below).
* Symmetric prototype stator (one- and two-sided): piezo-ring inner radius from the mean 18-sector
  capacitance of the four Table 3.4 rows, plate thickness from f_R-R = 28.935 kHz, tooth radial width (which
  places the piezo ring: its outer edge is 20 mil inside the teeth, 3.1.6) from the two Table 3.4 k_eff.
* Rotor families: the connecting-flange thickness is the thinnest (0.1 mm steps) for which the B0,9 deflection
  of every rotor of the array peaks at the lip and not inside the flange (3.1.5: the B0,n modes "are
  predominantly influenced by the geometry of the thick outer ring ... lip"; 5.3.1: FEM-like shapes); the lip
  radial width from f_R-R: USR60 family on the 0.125 in row, prototype family by least squares on log f over
  the four one-sided rows (the two-sided rotors share lip and flange, 3.1.4; their hub is a judgement and the
  residual is reported).

Capacitance: compared at the documented low-field limit (0 V_p, materials.Piezoceramic) with the model's
quasi-static capacitance C_p + ΘᵀK⁻¹Θ (motors.quasistatic_capacitance), because the measured backbone
capacitance is that of the bonded (partially clamped) ceramic at frequencies where the B0,N modes respond
quasi-statically.

k_eff (Table 3.4) is a measured stator property, not motor performance. It is read off the emulator's
admittance of one array, the other grounded, as the thesis read it (3.2.1, (3.3)): k² = (f_a² − f_r²)/f_a² with
f_r = max |Y| and f_a = min |Y| of the higher B0,N mode, at low field and 20 °C with the non-ideal split and
mode rotation of Table 5.4 / Table 3.5, the modes damped so that the same trace reads the Q_m of that row
(motor.modal_quality_factor; at k²Q_m ~ 3 the reading exceeds the f_s/f_p definition by up to 10 %), on the
array more strongly coupled to that mode (whose anti-resonance was measurable), over the backbone of the
quasi-static capacitance (structure.admittance).
The model neglects tooth stiffness (5.3.1); its effect on k_eff is estimated by giving the teeth their radial
(fin) bending stiffness, scaled so that the stator frequency rises by the thesis's own f_FEM/f_R-R of Table
5.4 (at most the full fin stiffness). That change b is the model's expected k_eff bias: the target is
k_meas/(1 + b), the tolerance |b|/2 (how well the fin emulation is known) + the measurement spread (free vs
clamped mock, one- vs two-sided stator: ±1.4 %) + the k_eff change for a mode-rotation error of ±λ/64 (the
vibrometer reading, Table 3.5) + that for a ±10 % error of Q_m (admittance vs vibrometer, 3.2.2). The USR60
row is a check only: its NEPEC N-61 constants are Table 3.6 supplier ratios (lower confidence; its
capacitance is 38 % high).

Table 4.1 and the chapter-4 performance curves are never used here.
"""

from __future__ import annotations

import argparse
import copy
import math
import sys
from dataclasses import replace

import numpy as np
import yaml
from scipy.linalg import eigh
from scipy.optimize import brentq, minimize_scalar

from ..physics.reference_data import rotor_fem_khz, stator_admittance, table_5_4
from ..physics.structure import admittance
from ..physics.structure import presets as P
from ..physics.structure.dimensions import (
    GAP,
    REFIT,
    copy_stator,
    dimension,
    layout,
    segment,
    set_rotor_flange,
    set_rotor_lip_width,
    set_shinsei_ring,
    set_symmetric_plate,
)
from ..physics.structure.materials import get_material
from ..physics.structure.motor import (
    _density,
    _elastic_of,
    _modes,
    array_models,
    build_motor,
    quasistatic_capacitance,
    stator_electromechanics,
)
from ..physics.structure.rayleigh_ritz import mass_matrix, radial_fin_stiffness, radial_shapes, stiffness_matrix

INCH = 0.0254
FLANGE_STEP = 1e-4  # resolution of the rotor flange thickness [m]
T_TABLE_3_4 = admittance.T_TABLE_3_4
SPREAD = 0.014  # measurement spread of k_eff: free/clamped mock, one-/two-sided stator (Table 3.4)
#: Table 3.4 rows of each preset's stator and the Table 5.4 rows giving its f_FEM/f_R-R
_CAP_ROWS = {"usr60": "usr60", "mock_shinsei": "mock_shinsei", "one_sided": "one_sided", "two_sided": "two_sided"}
_FEM_ROW = {"usr60": "mock_shinsei", "mock_shinsei": "mock_shinsei", "one_sided": "one_sided", "two_sided": "two_sided"}


def raw(name: str) -> dict:
    data, _, _ = P._read(name)
    return data


def _parse(data, name, rotor=None) -> P.Preset:
    """The a-priori preset of a mapping (its sections as written)."""
    return P.parse_preset(copy.deepcopy(data), name, rotor=rotor, track="a_priori")


# --------------------------------------------------------------------------------------------------
# model evaluations
# --------------------------------------------------------------------------------------------------
def stator_f_rr(data, name) -> float:
    return float(build_motor(_parse(data, name), damping="material").stator.f_rr)


def rotor_f_rr(data, name, key) -> float:
    p = _parse(data, name, rotor=key)
    m = _modes(p.rotor.section, p.n_waves, p.n_w, p.n_inplane, p.rotor.modal.mode_index)
    return float(math.sqrt(m.omega2[m.index]) / (2 * math.pi))


def cap_nf(data, name) -> tuple[float, float]:
    ca, cb, _ = quasistatic_capacitance(_parse(data, name), drive_voltage=0.0, temperature=T_TABLE_3_4)
    return ca.real * 1e9, cb.real * 1e9


def _table_cap(stator):
    return [r for r in stator_admittance() if r["stator"].startswith(stator)]


def keff_pct(p: P.Preset, q_scale: float = 1.0) -> tuple[float, float]:
    """k_eff [%] of arrays A and B as Table 3.4 measured it (3.2.1, (3.3)): f_r = max |Y|, f_a = the following
    min |Y| of the higher B0,N mode in the emulator's admittance of one array, the other grounded, at low field
    and 20 °C with the preset's split and mode rotation and its measured damping
    (:func:`~..physics.structure.motor.array_models`); ``q_scale`` scales the modal Q (error estimate). At
    k_eff² Q_m ~ 3 this reading exceeds the f_s/f_p value by up to 10 %."""
    models = array_models(p)
    out = []
    for m in models:
        lam = m.lam.real * (1.0 + 1j * (m.lam.imag / m.lam.real) / q_scale)
        out.append(100.0 * admittance.read(replace(m, lam=lam)).k_eff)
    return out[0], out[1]


def keff_rows(name: str) -> list[float]:
    """k_eff [%] of the Table 3.4 rows of a preset's stator that report k_eff (the clamped mock's only: the
    motor clamps its hub)."""
    key = P.load_preset(name).stator_modal.admittance
    return [r["k_eff_pct"] for r in stator_admittance() if r["stator"] == key and r["k_eff_pct"]]


def keff_measured(p: P.Preset, q_scale: float = 1.0) -> float:
    """The model's reading of the k_eff Table 3.4 reports: on the array more strongly coupled to the higher mode
    (the one whose anti-resonance was measurable, :func:`~..physics.structure.motor.read_array`)."""
    return float(max(keff_pct(p, q_scale)))


def _fin_mode(p: P.Preset, scale: float):
    em = stator_electromechanics(p, 0.0, T_TABLE_3_4, 0.0)
    m = em["modes"]
    asm = m.asm
    M = mass_matrix(asm, _density)
    K = stiffness_matrix(asm, _elastic_of(0.0, T_TABLE_3_4, 2 * math.pi * 40e3, 313.15)).real
    if scale > 0.0:
        K = K + radial_fin_stiffness(asm, lambda name: get_material(name).E, scale)
    w2, V = eigh(K, M, subset_by_index=[0, min(8, M.shape[0]) - 1])
    i = int(np.argmax(np.abs(V.T @ M @ m.vec)))  # the B0,N mode, followed by its overlap with the rigid-teeth one
    v = V[:, i]
    th = float(abs(v @ em["A"][0].real))
    return math.sqrt(w2[i]) / (2 * math.pi), th, float(em["A"][3].real)


def tooth_stiffness_bias(p: P.Preset, fem_ratio: float) -> dict:
    """Emulated effect of the neglected tooth stiffness (5.3.1) on k_eff.

    The teeth get ``scale`` × their radial fin stiffness (rayleigh_ritz.radial_fin_stiffness), ``scale`` in
    [0, 1] chosen so that the stator's R-R frequency rises by ``fem_ratio`` = f_FEM/f_R-R (Table 5.4). At the
    emulator's eigenvalue (updated to the measured frequency either way, (5.10)) and C_p, k_eff changes by
    b = k(Θ̃_fin)/k(Θ̃) − 1. Returns {"scale", "df_pct", "b"}.
    """
    f0, th0, cp = _fin_mode(p, 0.0)
    lam = (2 * math.pi * p.stator_modal.f_ideal) ** 2

    def k(th):
        return th / math.sqrt(lam * cp + th * th)

    if fem_ratio <= 1.0:
        s = 0.0
    elif _fin_mode(p, 1.0)[0] / f0 <= fem_ratio:
        s = 1.0
    else:
        s = brentq(lambda x: _fin_mode(p, x)[0] / f0 - fem_ratio, 1e-6, 1.0, xtol=1e-5)
    f1, th1, _ = _fin_mode(p, s)
    return {"scale": s, "df_pct": 100 * (f1 / f0 - 1), "b": k(th1) / k(th0) - 1}


def keff_constraint(p: P.Preset) -> dict:
    """Model k_eff, measured value, bias-corrected target and tolerance (module docstring)."""
    measured = float(np.mean(keff_rows(p.name)))
    t54 = table_5_4()[(_FEM_ROW[p.name], "stator")]
    fem_ratio = t54["f_fem_khz"] / t54["f_rayleigh_ritz_khz"]
    model = keff_measured(p)
    bias = tooth_stiffness_bias(p, fem_ratio)
    dtheta = 2 * math.pi / p.n_waves / 64  # ±λ/64
    rot = [
        keff_measured(replace(p, stator_modal=replace(p.stator_modal, mode_rotation=p.stator_modal.mode_rotation + d)))
        for d in (-dtheta, dtheta)
    ]
    u_rot = max(abs(k / model - 1.0) for k in rot)
    qs = [keff_measured(p, f) for f in (1.0 / 1.1, 1.1)]  # Q_m by admittance and vibrometer differ ~10 % (3.2.2)
    u_q = max(abs(k / model - 1.0) for k in qs)
    tol = abs(bias["b"]) / 2 + SPREAD + u_rot + u_q
    target = measured / (1.0 + bias["b"])
    return {
        "measured": measured,
        "model": model,
        "lossless": 100.0 * max(admittance.lossless_keff(m) for m in array_models(p)),
        "target": target,
        "tol": tol,
        "bias": bias,
        "u_rot": u_rot,
        "u_q": u_q,
        "err": model / target - 1.0,
        "ok": abs(model / target - 1.0) <= tol,
    }


def flange_bulge(p: P.Preset) -> float:
    """max W over the rotor inward of the lip / W at the lip's inner edge, for the selected rotor: 1.0 when the
    deflection rises all the way to the lip (lip-dominated B0,N mode), > 1 when the flange bulges above it."""
    sec = p.rotor.section
    m = _modes(sec, p.n_waves, p.n_w, p.n_inplane, p.rotor.modal.mode_index)
    lip_in = min(s.r_in for s in sec.segments if s.name == "lip")
    r = np.linspace(m.asm.basis.a, lip_in, 2001)
    W = np.abs(radial_shapes(m.asm, m.vec, r)[0])
    return float(W.max() / W[-1])


def lip_flange_ratio(p: P.Preset) -> float:
    """W at the mean contact radius / max |W| over the rotor inward of the lip (> 1: the lip dominates)."""
    sec = p.rotor.section
    m = _modes(sec, p.n_waves, p.n_w, p.n_inplane, p.rotor.modal.mode_index)
    lip_in = min(s.r_in for s in sec.segments if s.name == "lip")
    r = np.linspace(m.asm.basis.a, lip_in, 2001)
    W = np.abs(radial_shapes(m.asm, m.vec, r)[0])
    wc = abs(radial_shapes(m.asm, m.vec, np.array([0.5 * sum(p.contact_r)]))[0][0])
    return float(wc / W.max())


def lip_sensitivities(name: str, key: str | None = None) -> tuple[float, float]:
    """(d ln f_R-R / d ln lip height, d ln f_R-R / d ln lip width) of a rotor (default: the preset's), by ±5 %
    central differences; 3.1.5: "particularly sensitive to the thickness of this lip but not so much to its
    width"."""
    data = raw(name)
    key = str(data["default_rotor"]) if key is None else key
    lip = segment(data, "rotor", "lip")
    w = lip["r_out_m"] - lip["r_in_m"]
    h = data["rotors"][key]["lip_height_in"]
    out = []
    for setter in (
        lambda d, s: d["rotors"][key].__setitem__("lip_height_in", h * s),
        lambda d, s: set_rotor_lip_width(d, w * s),
    ):
        f = []
        for s in (0.95, 1.05):
            d = copy.deepcopy(data)
            setter(d, s)
            f.append(rotor_f_rr(d, name, key))
        out.append(math.log(f[1] / f[0]) / math.log(1.05 / 0.95))
    return out[0], out[1]


def contact_numbers(motor) -> dict:
    """Contact-relevant modal numbers at the mean contact radius (for the nonlinear model's owners): stator and
    rotor W, Vt [kg^-½], modal masses 1/W² [kg], and the full-contact stiffness ratio
    π k_n ∫W_s² r dr / Re λ_s over the contact annulus, k_n = motor.contact.springs(2π f_ideal)[0]
    (λ_s: the updated eigenvalue of mode c, 5.10)."""
    c = motor.contact
    rc = 0.5 * (c.r_in + c.r_out)
    ws, vs = (float(x[0]) for x in motor.stator.surface(rc))
    wr, vr = (float(x[0]) for x in motor.rotor.surface(rc))
    f_ideal = float(np.sqrt(motor.stator.lam.real.mean()) / (2 * math.pi))
    kn = c.springs(2 * math.pi * f_ideal)[0]
    x, w = np.polynomial.legendre.leggauss(40)
    r = 0.5 * (c.r_out - c.r_in) * x + rc
    wq = 0.5 * (c.r_out - c.r_in) * w
    integral = float(np.sum(wq * motor.stator.surface(r)[0] ** 2 * r))
    return {
        "r_c": rc,
        "width": c.r_out - c.r_in,
        "W_s": ws,
        "Vt_s": vs,
        "W_r": wr,
        "Vt_r": vr,
        "m_s": 1.0 / ws**2,
        "m_r": 1.0 / wr**2,
        "k_n": kn,
        "ratio": math.pi * kn * integral / float(motor.stator.lam[0].real),
    }


# --------------------------------------------------------------------------------------------------
# fits
# --------------------------------------------------------------------------------------------------
def _keff_target(data, name):
    c = keff_constraint(_parse(data, name))
    return c["target"], c


def constraint_targets(name: str) -> tuple[float, float]:
    """(capacitance [nF] of one array of ``name``'s stator, Table 5.4 f_R-R [Hz]) its geometry is fitted to: the
    mock's rows for the Shinsei stator, the mean 18-sector value of the four symmetric-stator rows (taken on the
    one-sided stator's 17 active sectors) for the prototypes."""
    if name in ("mock_shinsei", "usr60"):
        c = float(np.mean([r["capacitance_nf"] for r in _table_cap("mock_shinsei")]))
        return c, table_5_4()[("mock_shinsei", "stator")]["f_rayleigh_ritz_khz"] * 1e3
    rows = _table_cap("one_sided") + _table_cap("two_sided")
    c18 = [r["capacitance_nf"] * (18 / 17 if r["stator"] == "one_sided" else 1.0) for r in rows]
    return float(np.mean(c18)) * 17 / 18, table_5_4()[("one_sided", "stator")]["f_rayleigh_ritz_khz"] * 1e3


def refit_constraints(data: dict, name: str, sweeps=8) -> dict:
    """Re-solve the stator's piezo inner radius (Table 3.4 C) and ring/plate thickness (Table 5.4 f_R-R) of the
    mapping of ``name`` (the mock Shinsei or the one-sided motor: the stator each family is fitted on) after any
    other dimension changed; sets them in ``data`` and returns {dimension name: value [m]}."""
    target_c, target_f = constraint_targets(name)
    radius, thickness = (dimension(data, n) for n in REFIT[layout(data)])
    r, h = radius.get(data), thickness.get(data)
    for _ in range(sweeps):
        before = (r, h)
        r = brentq(lambda x: (radius.set(data, x), cap_nf(data, name)[0])[1] - target_c, 0.85 * r, 1.15 * r,
                   xtol=1e-8)
        radius.set(data, r)
        h = brentq(lambda x: (thickness.set(data, x), stator_f_rr(data, name))[1] - target_f, 0.3 * h, 3.0 * h,
                   xtol=1e-8)
        thickness.set(data, h)
        if max(abs(a - b) for a, b in zip(before, (r, h), strict=True)) < 2e-7:
            break
    return {radius.name: r, thickness.name: h}


def fit_shinsei(verbose=True, sweeps=8):
    """Mock/USR60 stator: r_p from C, h from f_R-R, tooth height from the bias-corrected k_eff of the mock."""
    data = raw("mock_shinsei")
    target_c = float(np.mean([r["capacitance_nf"] for r in _table_cap("mock_shinsei")]))
    target_f = table_5_4()[("mock_shinsei", "stator")]["f_rayleigh_ritz_khz"] * 1e3
    ring, t = segment(data, "stator", "ring"), data["stator"]["teeth"][0]
    r_p, h = ring["r_in_m"], ring["layers"][0]["z_top_m"] - ring["layers"][0]["z_bottom_m"]
    th = t["z_tip_m"] - t["z_base_m"]

    def solve_h(r_p, th, h0):
        return brentq(
            lambda x: stator_f_rr(set_shinsei_ring(data, r_p, x, th), "mock") - target_f, 1.0e-3, 5e-3, xtol=1e-8
        )

    for _ in range(sweeps):  # alternate until the three dimensions no longer move (< 0.2 um)
        before = (r_p, h, th)
        r_p = brentq(lambda x: cap_nf(set_shinsei_ring(data, x, h, th), "mock")[0] - target_c, 0.014, 0.027, xtol=1e-8)
        h = solve_h(r_p, th, h)
        target_k, _ = _keff_target(set_shinsei_ring(data, r_p, h, th), "mock_shinsei")

        def g(x, r_p=r_p, h=h, target_k=target_k):
            hx = solve_h(r_p, x, h)
            return keff_measured(_parse(set_shinsei_ring(data, r_p, hx, x), "mock_shinsei")) - target_k

        th = brentq(g, 0.5e-3, 3.0e-3, xtol=1e-8)
        h = solve_h(r_p, th, h)
        if max(abs(a - b) for a, b in zip(before, (r_p, h, th), strict=True)) < 2e-7:
            break
    set_shinsei_ring(data, r_p, h, th)
    out = {"ring/piezo inner radius r_p [m]": r_p, "ring thickness h [m]": h, "tooth height [m]": th}
    if verbose:
        print(
            f"mock_shinsei/usr60 stator: target C = {target_c:.3f} nF, f_R-R = {target_f:.1f} Hz, k_eff target "
            f"{_keff_target(data, 'mock_shinsei')[0]:.3f} %"
        )
        for k, v in out.items():
            print(f"  {k}: {v:.6f}")
    return out


def fit_symmetric(verbose=True, sweeps=8):
    """Prototype stator: r_pi from C, h from f_R-R, tooth radial width from the two k_eff (one-, two-sided)."""
    data = raw("one_sided")
    two = raw("two_sided")
    rows = _table_cap("one_sided") + _table_cap("two_sided")
    c18 = [r["capacitance_nf"] * (18 / 17 if r["stator"] == "one_sided" else 1.0) for r in rows]
    target_c17 = float(np.mean(c18)) * 17 / 18  # the one-sided arrays have 17 active sectors
    target_f = table_5_4()[("one_sided", "stator")]["f_rayleigh_ritz_khz"] * 1e3
    pp, pt = segment(data, "stator", "plate_piezo"), segment(data, "stator", "plate_teeth")
    r_pi, h = pp["r_in_m"], pp["layers"][0]["z_top_m"] - pp["layers"][0]["z_bottom_m"]
    tw = pt["r_out_m"] - data["stator"]["teeth"][0]["r_tip_in_m"]

    def solve_h(r_pi, tw):
        return brentq(
            lambda x: stator_f_rr(set_symmetric_plate(data, r_pi, x, tw), "one") - target_f, 1e-3, 6e-3, xtol=1e-8
        )

    def log_err(targets):
        k1 = keff_measured(_parse(data, "one_sided"))
        k2 = keff_measured(_parse(copy_stator(two, data), "two_sided"))
        return 0.5 * (math.log(k1 / targets[0]) + math.log(k2 / targets[1]))

    for _ in range(sweeps):  # alternate until the three dimensions no longer move (< 0.2 um)
        before = (r_pi, h, tw)
        r_po = pt["r_out_m"] - tw - GAP
        r_pi = brentq(
            lambda x: cap_nf(set_symmetric_plate(data, x, h, tw), "one")[0] - target_c17,
            0.0125,
            r_po - 1e-3,
            xtol=1e-8,
        )
        h = solve_h(r_pi, tw)
        set_symmetric_plate(data, r_pi, h, tw)
        targets = (_keff_target(data, "one_sided")[0], _keff_target(copy_stator(two, data), "two_sided")[0])

        def g(x, r_pi=r_pi, targets=targets):
            hx = solve_h(r_pi, x)
            set_symmetric_plate(data, r_pi, hx, x)
            return log_err(targets)

        tw = brentq(g, 1.0e-3, 5.0e-3, xtol=1e-8)
        h = solve_h(r_pi, tw)
        if max(abs(a - b) for a, b in zip(before, (r_pi, h, tw), strict=True)) < 2e-7:
            break
    set_symmetric_plate(data, r_pi, h, tw)
    out = {
        "piezo inner radius r_pi [m]": r_pi,
        "plate thickness h [m]": h,
        "tooth radial width [m]": tw,
        "piezo outer radius [m]": pt["r_out_m"] - tw - GAP,
    }
    if verbose:
        print(
            f"symmetric stator: target C(17 sectors) = {target_c17:.3f} nF (18: {target_c17 * 18 / 17:.3f}), "
            f"f_R-R = {target_f:.1f} Hz, k_eff targets {targets[0]:.3f} / {targets[1]:.3f} %"
        )
        for k, v in out.items():
            print(f"  {k}: {v:.6f}")
    return out


def _rotor_keys(data):
    return [str(k) for k in data["rotors"]]


#: admissible lip radial widths [m]: wide enough to carry the polymer contact, narrower than any lip is tall (3.1.5)
LIP_WIDTH_RANGE = (1.0e-3, 2.4e-3)


def _fit_lip_width(data, name, targets: dict) -> float | None:
    """Lip width reproducing ``targets`` (key -> f_R-R [Hz]; least squares on log f for several rows), or None
    when no admissible width reproduces every row within 3 %."""
    keys = list(targets)
    tg = np.array([targets[k] for k in keys])
    lo, hi = LIP_WIDTH_RANGE

    def freqs(x):
        set_rotor_lip_width(data, x)
        return np.array([rotor_f_rr(data, name, k) for k in keys])

    if len(keys) == 1:
        a, b = freqs(lo)[0] - tg[0], freqs(hi)[0] - tg[0]
        if a * b > 0:
            return None
        w = brentq(lambda x: freqs(x)[0] - tg[0], lo, hi, xtol=1e-8)
    else:
        w = float(
            minimize_scalar(
                lambda x: float(np.sum(np.log(freqs(x) / tg) ** 2)),
                bounds=(lo, hi),
                method="bounded",
                options={"xatol": 1e-8},
            ).x
        )
    if np.max(np.abs(freqs(w) / tg - 1.0)) > 0.03:
        return None
    return w


def _max_bulge(arrays) -> float:
    return max(flange_bulge(_parse(d, n, rotor=k)) for d, n in arrays for k in _rotor_keys(d))


def _fit_rotor_family(datas, name, targets, verbose, label):
    """Thinnest flange (FLANGE_STEP grid) with a lip-dominated B0,9 mode for every rotor of ``datas``; lip width
    refitted to ``targets`` at each step. ``datas[0]`` is the array the targets belong to."""
    t_f = 0.6e-3
    while True:
        for d in datas:
            set_rotor_flange(d, t_f)
        w = _fit_lip_width(datas[0], name, targets)
        if w is None:  # f_R-R not reachable with any lip width at this flange
            t_f = round(t_f + FLANGE_STEP, 7)
            continue
        for d in datas:
            set_rotor_lip_width(d, w)
        bulge = _max_bulge([(d, name) for d in datas])
        if verbose:
            print(f"  {label}: flange {t_f * 1e3:.1f} mm -> lip width {w * 1e3:.4f} mm, max flange bulge {bulge:.4f}")
        if bulge <= 1.0 + 1e-4 or t_f > 4e-3:
            return t_f, w
        t_f = round(t_f + FLANGE_STEP, 7)


def fit_usr60_rotor(verbose=True):
    data = raw("usr60")
    target = table_5_4()[("mock_shinsei", "rotor_0.125")]["f_rayleigh_ritz_khz"] * 1e3
    t_f, w = _fit_rotor_family([data], "usr60", {"0.125": target}, verbose, "usr60 rotors")
    if verbose:
        print(f"usr60 rotor: f_R-R(0.125) target {target:.0f} Hz -> flange {t_f:.4f} m, lip radial width {w:.6f} m")
    return {"flange thickness [m]": t_f, "lip radial width [m]": w}


def fit_prototype_rotors(verbose=True):
    data, two = raw("one_sided"), raw("two_sided")
    t54 = table_5_4()
    keys = ("0.150", "0.160", "0.170", "0.180")
    targets = {k: t54[("one_sided", f"rotor_{k}")]["f_rayleigh_ritz_khz"] * 1e3 for k in keys}
    t_f, w = _fit_rotor_family([data, two], "proto", targets, verbose, "prototype rotors")
    tgt2 = t54[("two_sided", "rotor_0.170")]["f_rayleigh_ritz_khz"] * 1e3
    f2 = rotor_f_rr(two, "two", "0.170")
    if verbose:
        print(
            f"prototype rotors: flange {t_f:.4f} m, lip radial width {w:.6f} m (least squares over {keys}); "
            f"two-sided f_R-R(0.170) {f2:.0f} Hz vs {tgt2:.0f} Hz ({100 * (f2 / tgt2 - 1):+.2f} %)"
        )
    return {"flange thickness [m]": t_f, "lip radial width [m]": w}


# --------------------------------------------------------------------------------------------------
# report
# --------------------------------------------------------------------------------------------------
MOTOR_MASS_G = {"usr60": 240.0, "mock_shinsei": 240.0, "one_sided": 420.0, "two_sided": 350.0}  # 3.1.1-3.1.4


def report(out=None) -> list[dict]:
    """Print and return one row per constraint: preset, item, target, achieved, error %."""
    out = sys.stdout if out is None else out
    rows = []

    def row(preset, item, target, achieved, unit, note=""):
        err = 100.0 * (achieved / target - 1.0) if target else float("nan")
        rows.append({"preset": preset, "item": item, "target": target, "achieved": achieved, "err_pct": err})
        print(
            f"  {item:<44s} thesis {target:10.3f} {unit:<4s} model {achieved:10.3f}  {err:+6.2f} %  {note}",
            file=out,
        )

    t54 = table_5_4()
    fem = rotor_fem_khz()
    for name in P.list_presets():
        p = P.load_preset(name, track="a_priori")
        print(f"\n== {name} (a-priori track; the calibrated one: reports.calibration) ==", file=out)
        m = build_motor(p)
        key = "stator"
        if (name, key) in t54:
            row(
                name,
                "stator f_R-R (Table 5.4)",
                t54[(name, key)]["f_rayleigh_ritz_khz"],
                m.stator.f_rr / 1e3,
                "kHz",
            )
        else:
            print(
                f"  stator f_R-R {m.stator.f_rr / 1e3:.3f} kHz (no thesis value; f_ideal "
                f"{p.stator_modal.f_ideal / 1e3:.3f} kHz)",
                file=out,
            )
        ca, cb, info = quasistatic_capacitance(p, drive_voltage=0.0, temperature=T_TABLE_3_4)
        for r, c in zip(_table_cap(_CAP_ROWS[name]), (ca, cb, ca, cb), strict=False):
            row(
                name,
                f"C {r['stator']}/{r['array']} (Table 3.4, quasi-static)",
                r["capacitance_nf"],
                c.real * 1e9,
                "nF",
            )
        kc = keff_constraint(p)
        row(
            name,
            "k_eff (Table 3.4, emulator admittance)",
            kc["measured"],
            kc["model"],
            "%",
            "check only (N-61 constants lower confidence)" if name == "usr60" else "",
        )
        b = kc["bias"]
        print(
            f"    tooth-stiffness emulation: fins x{b['scale']:.2f} raise f_R-R {b['df_pct']:+.2f} % "
            f"(Table 5.4 f_FEM/f_R-R), k_eff {100 * b['b']:+.2f} % -> target {kc['target']:.3f} %, model "
            f"{100 * kc['err']:+.2f} % of it, tolerance +-{100 * kc['tol']:.1f} % "
            f"(rotation +-lambda/64: {100 * kc['u_rot']:.1f} %, Q_m +-10 %: {100 * kc['u_q']:.1f} %) "
            f"{'ok' if kc['ok'] else 'OUTSIDE'}; f_s/f_p value {kc['lossless']:.3f} %",
            file=out,
        )
        ms = m.info["stator_mass_kg"] * 1e3
        mr = m.rotor_mass * 1e3 * (2 if p.two_sided else 1)
        print(
            f"  stator mass {ms:.1f} g, rotor(s) {mr:.1f} g: {ms + mr:.0f} g of the {MOTOR_MASS_G[name]:.0f} g motor "
            f"(housing, shaft, bearings, springs the rest)",
            file=out,
        )
        prev = None
        for rk in p.rotor_keys:
            pr = p.with_rotor(rk)
            mr_ = _modes(pr.rotor.section, pr.n_waves, pr.n_w, pr.n_inplane, pr.rotor.modal.mode_index)
            f = math.sqrt(mr_.omega2[mr_.index]) / (2 * math.pi) / 1e3
            rs = pr.rotor
            mass = rs.section.mass_properties(_density)[0] * 1e3
            lip = f"{rs.lip_height / INCH:.3f}"
            ffem = fem.get((name if name != "mock_shinsei" else "usr60", lip))
            trend = "" if prev is None else ("rises" if f > prev else "DOES NOT RISE")
            prev = f if rk != "nom" else prev
            if rs.f_rr_thesis:
                row(name, f"rotor {rk} f_R-R (Table 5.4)", rs.f_rr_thesis / 1e3, f, "kHz", trend)
            fem_s = f"{ffem:.3f}" if ffem else "none (extrapolated f_ideal)"
            ratio = f"{ffem / f:.3f}" if ffem else "-"
            bulge = flange_bulge(pr)
            print(
                f"  rotor {rk:<6s} lip {lip} in: f_R-R {f:8.3f} kHz, FEM {fem_s} kHz, FEM/RR {ratio}, "
                f"f_ideal {rs.modal.f_ideal / 1e3:.3f} kHz, mass {mass:.1f} g {trend}; lip/flange W "
                f"{lip_flange_ratio(pr):.3f}, {'lip-dominated' if bulge <= 1.0 + 1e-3 else 'FLANGE BULGES'}",
                file=out,
            )
        s_h, s_w = lip_sensitivities(name)
        print(
            f"  rotor {p.rotor_key} lip sensitivity: d ln f/d ln height {s_h:.2f}, d ln f/d ln width {s_w:.2f} "
            f"(3.1.5: sensitive to the lip thickness, not so much to its width)",
            file=out,
        )
        cn = contact_numbers(m)
        print(
            f"  contact ({m.rotor_key}, r_c {cn['r_c'] * 1e3:.2f} mm, width {cn['width'] * 1e3:.2f} mm): "
            f"W_s {cn['W_s']:.3f} Vt_s {cn['Vt_s']:.3f} W_r {cn['W_r']:.3f} Vt_r {cn['Vt_r']:.3f} kg^-1/2; "
            f"1/W_s^2 {cn['m_s'] * 1e3:.1f} g, 1/W_r^2 {cn['m_r'] * 1e3:.2f} g; "
            f"pi k_n int W_s^2 r dr / Re lam_s = {cn['ratio']:.3f}",
            file=out,
        )
    return rows


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m twm_model.reports.fit_geometry", description=__doc__.split("\n")[0])
    ap.add_argument("--fit", action="store_true", help="re-solve the fitted dimensions and print them")
    a = ap.parse_args(argv)
    if a.fit:
        fit_shinsei()
        fit_symmetric()
        fit_usr60_rotor()
        fit_prototype_rotors()
        return 0
    report()
    return 0


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())


__all__ = [
    "constraint_targets",
    "contact_numbers",
    "copy_stator",
    "fit_prototype_rotors",
    "fit_shinsei",
    "fit_symmetric",
    "fit_usr60_rotor",
    "flange_bulge",
    "keff_constraint",
    "keff_measured",
    "keff_pct",
    "keff_rows",
    "lip_flange_ratio",
    "lip_sensitivities",
    "main",
    "refit_constraints",
    "report",
    "tooth_stiffness_bias",
    "yaml",
]
