"""Reproducible estimation of the cross-section dimensions the thesis gives only as figures (issue 3).

``python -m twm_model.physics.fit_geometry``          prints, per preset, every constraint and the value the
                                                      packaged YAML achieves (Table 5.4 f_R-R, Table 3.4 C,
                                                      rotor trend vs Tables 3.2/3.3, masses, k_eff);
``python -m twm_model.physics.fit_geometry --fit``    re-solves the fitted dimensions from the constraints
                                                      and prints the values to put in the YAML files.

Fitted dimensions (all others are recorded judgements in the YAML files):

* USR60 / mock Shinsei stator (shared geometry, fitted on the mock because the thesis's constraints are
  for PZT-4): piezo-ring (= thick ring = tooth base) inner radius from the Table 3.4 capacitance, and ring
  thickness from the Table 5.4 f_R-R (alternating 1-D root solves to a joint solution).
* Symmetric prototype stator (one- and two-sided): piezo-ring inner radius from the mean 18-sector
  capacitance of the four Table 3.4 rows, plate thickness from f_R-R = 28.935 kHz.
* USR60 rotor family: lip radial width from f_R-R(0.125 in) = 59.402 kHz.
* Prototype rotor family: lip radial width by least squares on log f over the four one-sided f_R-R rows
  (the two-sided rotors share lip and flange; their larger bore is a judgement, residual reported).

Capacitance: compared at the documented low-field limit (0 V_p, materials.Piezoceramic) with the model's
quasi-static capacitance C_p + ΘᵀK⁻¹Θ (motors.quasistatic_capacitance), because the measured backbone
capacitance is that of the bonded (partially clamped) ceramic at frequencies where the B0,N modes respond
quasi-statically. Table 4.1 and the chapter-4 performance curves are never used here.
"""

from __future__ import annotations

import argparse
import copy
import math
import sys

import numpy as np
import yaml
from scipy.optimize import brentq, minimize_scalar

from . import presets as P
from .motor import _density, _modes, build_motor, quasistatic_capacitance
from .reference_data import rotor_fem_khz, stator_admittance, table_5_4

INCH = 0.0254
PZT = 0.0005


def raw(name: str) -> dict:
    data, _, _ = P._read(name)
    return data


def _seg(data, body, name):
    return next(s for s in data[body]["segments"] if s["name"] == name)


# --------------------------------------------------------------------------------------------------
# setters keeping each geometry consistent
# --------------------------------------------------------------------------------------------------
def set_shinsei_ring(data, r_p=None, h=None):
    """USR60/mock: ring inner radius r_p (= piezo inner radius = tooth base inner radius = flange outer
    radius) and ring thickness h (substrate symmetric about z = 0, flange flush with the underside)."""
    st = data["stator"]
    ring, flange = _seg(data, "stator", "ring"), _seg(data, "stator", "flange")
    sub, pz = ring["layers"][0], ring["layers"][1]
    if h is None:
        h = sub["z_top_m"] - sub["z_bottom_m"]
    if r_p is None:
        r_p = ring["r_in_m"]
    t_f = flange["layers"][0]["z_top_m"] - flange["layers"][0]["z_bottom_m"]
    tooth_h = st["teeth"][0]["z_tip_m"] - st["teeth"][0]["z_base_m"]
    sub["z_bottom_m"], sub["z_top_m"] = -h / 2, h / 2
    pz["z_bottom_m"], pz["z_top_m"] = -h / 2 - PZT, -h / 2
    flange["layers"][0]["z_bottom_m"], flange["layers"][0]["z_top_m"] = -h / 2, -h / 2 + t_f
    flange["r_out_m"] = ring["r_in_m"] = r_p
    t = st["teeth"][0]
    t["z_base_m"], t["z_tip_m"] = h / 2, h / 2 + tooth_h
    t["r_base_in_m"] = r_p
    return data


def set_symmetric_plate(data, r_pi=None, h=None):
    """Prototype stator: piezo inner radius r_pi (= web outer radius) and plate thickness h."""
    st = data["stator"]
    web, pp, pt = (_seg(data, "stator", n) for n in ("web", "plate_piezo", "plate_teeth"))
    if h is None:
        h = pp["layers"][0]["z_top_m"] - pp["layers"][0]["z_bottom_m"]
    if r_pi is not None:
        web["r_out_m"] = pp["r_in_m"] = r_pi
    for seg in (pp, pt):
        seg["layers"][0]["z_bottom_m"], seg["layers"][0]["z_top_m"] = -h / 2, h / 2
    pp["layers"][1]["z_bottom_m"], pp["layers"][1]["z_top_m"] = -h / 2 - PZT, -h / 2
    pp["layers"][2]["z_bottom_m"], pp["layers"][2]["z_top_m"] = h / 2, h / 2 + PZT
    for t in st["teeth"]:
        th = abs(t["z_tip_m"] - t["z_base_m"])
        sgn = 1.0 if t["z_tip_m"] > t["z_base_m"] else -1.0
        t["z_base_m"] = sgn * h / 2
        t["z_tip_m"] = sgn * (h / 2 + th)
    return data


def set_rotor_flange(data, t_f):
    """Rotor flange thickness (inner and outer flange, symmetric about z = 0; hub/ridge bottoms follow)."""
    for s in data["rotor"]["segments"]:
        if s["name"] == "lip":
            continue
        s["layers"][0]["z_bottom_m"] = -t_f / 2
        if s["name"] in ("inner_flange", "outer_flange"):
            s["layers"][0]["z_top_m"] = t_f / 2
    return data


def set_rotor_lip_width(data, w):
    """Rotor lip radial width w at fixed outer radius; flange, polymer ring and contact annulus follow."""
    lip, fl = _seg(data, "rotor", "lip"), _seg(data, "rotor", "outer_flange")
    lip["r_in_m"] = fl["r_out_m"] = data["rotor"]["polymer"]["r_in_m"] = lip["r_out_m"] - w
    tip_in = max(t["r_tip_in_m"] for t in data["stator"]["teeth"])
    data["contact"]["r_in_m"] = max(lip["r_in_m"], tip_in)
    return data


def set_rotor_hub_inner(data, r):
    _seg(data, "rotor", "hub")["r_in_m"] = r
    return data


# --------------------------------------------------------------------------------------------------
# model evaluations
# --------------------------------------------------------------------------------------------------
def stator_f_rr(data, name) -> float:
    p = P.parse_preset(copy.deepcopy(data), name)
    return float(build_motor(p).stator.f_rr)


def rotor_f_rr(data, name, key) -> float:
    p = P.parse_preset(copy.deepcopy(data), name, rotor=key)
    m = _modes(p.rotor.section, p.n_waves, p.n_w, p.n_inplane, p.rotor.modal.mode_index)
    return float(math.sqrt(m.omega2[m.index]) / (2 * math.pi))


def cap_nf(data, name) -> tuple[float, float]:
    p = P.parse_preset(copy.deepcopy(data), name)
    ca, cb, _ = quasistatic_capacitance(p, drive_voltage=0.0, temperature=293.15)
    return ca.real * 1e9, cb.real * 1e9


def _table_cap(stator):
    return [r for r in stator_admittance() if r["stator"].startswith(stator)]


# --------------------------------------------------------------------------------------------------
# fits
# --------------------------------------------------------------------------------------------------
def fit_shinsei(verbose=True):
    data = raw("mock_shinsei")
    target_c = float(np.mean([r["capacitance_nf"] for r in _table_cap("mock_shinsei")]))
    target_f = table_5_4()[("mock_shinsei", "stator")]["f_rayleigh_ritz_khz"] * 1e3
    ring = _seg(data, "stator", "ring")
    r_p, h = ring["r_in_m"], ring["layers"][0]["z_top_m"] - ring["layers"][0]["z_bottom_m"]
    for _ in range(6):
        r_p = brentq(
            lambda x: cap_nf(set_shinsei_ring(data, r_p=x, h=h), "mock")[0] - target_c,
            0.014,
            0.027,
            xtol=1e-6,
        )
        h = brentq(
            lambda x: stator_f_rr(set_shinsei_ring(data, r_p=r_p, h=x), "mock") - target_f,
            1.0e-3,
            5e-3,
            xtol=1e-7,
        )
    set_shinsei_ring(data, r_p, h)
    out = {"ring/piezo inner radius r_p [m]": r_p, "ring thickness h [m]": h}
    if verbose:
        print(f"mock_shinsei/usr60 stator: target C = {target_c:.3f} nF, f_R-R = {target_f:.1f} Hz")
        for k, v in out.items():
            print(f"  {k}: {v:.6f}")
    return out


def fit_symmetric(verbose=True):
    data = raw("one_sided")
    rows = _table_cap("one_sided") + _table_cap("two_sided")
    c18 = [r["capacitance_nf"] * (18 / 17 if r["stator"] == "one_sided" else 1.0) for r in rows]
    target_c17 = float(np.mean(c18)) * 17 / 18  # the one-sided arrays have 17 active sectors
    target_f = table_5_4()[("one_sided", "stator")]["f_rayleigh_ritz_khz"] * 1e3
    pp = _seg(data, "stator", "plate_piezo")
    r_pi, h = pp["r_in_m"], pp["layers"][0]["z_top_m"] - pp["layers"][0]["z_bottom_m"]
    for _ in range(6):
        r_pi = brentq(
            lambda x: cap_nf(set_symmetric_plate(data, r_pi=x, h=h), "one")[0] - target_c17,
            0.0125,
            0.032,
            xtol=1e-6,
        )
        h = brentq(
            lambda x: stator_f_rr(set_symmetric_plate(data, r_pi=r_pi, h=x), "one") - target_f,
            1e-3,
            6e-3,
            xtol=1e-7,
        )
    out = {"piezo inner radius r_pi [m]": r_pi, "plate thickness h [m]": h}
    if verbose:
        print(
            f"symmetric stator: target C(17 sectors) = {target_c17:.3f} nF (18: {target_c17 * 18 / 17:.3f}), "
            f"f_R-R = {target_f:.1f} Hz"
        )
        for k, v in out.items():
            print(f"  {k}: {v:.6f}")
    return out


def fit_usr60_rotor(verbose=True):
    data = raw("usr60")
    target = table_5_4()[("mock_shinsei", "rotor_0.125")]["f_rayleigh_ritz_khz"] * 1e3
    w = brentq(
        lambda x: rotor_f_rr(set_rotor_lip_width(data, x), "usr60", "0.125") - target,
        1.2e-3,
        2.6e-3,
        xtol=1e-7,
    )
    if verbose:
        print(f"usr60 rotor: f_R-R(0.125) target {target:.0f} Hz -> lip radial width {w:.6f} m")
    return {"lip radial width [m]": w}


def fit_prototype_rotors(verbose=True):
    data = raw("one_sided")
    t54 = table_5_4()
    keys = ("0.150", "0.160", "0.170", "0.180")
    targets = np.array([t54[("one_sided", f"rotor_{k}")]["f_rayleigh_ritz_khz"] * 1e3 for k in keys])

    def cost(x):
        set_rotor_lip_width(data, x)
        f = np.array([rotor_f_rr(data, "one", k) for k in keys])
        return float(np.sum(np.log(f / targets) ** 2))

    res = minimize_scalar(cost, bounds=(1.5e-3, 3.5e-3), method="bounded", options={"xatol": 1e-7})
    w = float(res.x)
    # two-sided rotors: same lip and flange (3.1.4); their hub (8 mm bore) is a judgement, and a larger bore
    # LOWERS f_R-R in this model, so the thesis's +1.5 % two-sided/one-sided difference is left as residual
    d2 = set_rotor_lip_width(raw("two_sided"), w)
    tgt2 = t54[("two_sided", "rotor_0.170")]["f_rayleigh_ritz_khz"] * 1e3
    f2 = rotor_f_rr(d2, "two", "0.170")
    if verbose:
        print(
            f"prototype rotors: lip radial width {w:.6f} m (least squares over {keys}); "
            f"two-sided f_R-R(0.170) {f2:.0f} Hz vs {tgt2:.0f} Hz ({100 * (f2 / tgt2 - 1):+.2f} %)"
        )
    return {"lip radial width [m]": w}


# --------------------------------------------------------------------------------------------------
# report
# --------------------------------------------------------------------------------------------------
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
        p = P.load_preset(name)
        print(f"\n== {name} ==", file=out)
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
        ca, cb, info = quasistatic_capacitance(p, drive_voltage=0.0, temperature=293.15)
        tab = {
            "usr60": "usr60",
            "mock_shinsei": "mock_shinsei",
            "one_sided": "one_sided",
            "two_sided": "two_sided",
        }[name]
        for r, c in zip(_table_cap(tab), (ca, cb, ca, cb), strict=False):
            row(
                name,
                f"C {r['stator']}/{r['array']} (Table 3.4, quasi-static)",
                r["capacitance_nf"],
                c.real * 1e9,
                "nF",
            )
        # effective coupling of array A with mode c: k² = ΔC/C with ΔC = Θ̃²/λ (quasi-static modal share)
        m0 = build_motor(p, drive_voltage=0.0, temperature=293.15)
        dc = (m0.stator.theta[0, 0] ** 2 / m0.stator.lam_rr).real
        k_eff = 100 * math.sqrt(dc / ca.real)
        kt = [r["k_eff_pct"] for r in _table_cap(tab) if r["k_eff_pct"]]
        if kt:
            row(name, "k_eff (Table 3.4, check only)", float(np.mean(kt)), k_eff, "%")
        print(
            f"  stator mass {m.info['stator_mass_kg'] * 1e3:.1f} g (body incl. hub; motor total: see 3.1)",
            file=out,
        )
        prev = None
        for rk in p.rotor_keys:
            pr = p.with_rotor(rk)
            mr = _modes(pr.rotor.section, pr.n_waves, pr.n_w, pr.n_inplane, pr.rotor.modal.mode_index)
            f = math.sqrt(mr.omega2[mr.index]) / (2 * math.pi) / 1e3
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
            print(
                f"  rotor {rk:<6s} lip {lip} in: f_R-R {f:8.3f} kHz, FEM {fem_s} kHz, FEM/RR {ratio}, "
                f"f_ideal {rs.modal.f_ideal / 1e3:.3f} kHz, mass {mass:.1f} g {trend}",
                file=out,
            )
    return rows


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(
        prog="python -m twm_model.physics.fit_geometry", description=__doc__.split("\n")[0]
    )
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
    "fit_prototype_rotors",
    "fit_shinsei",
    "fit_symmetric",
    "fit_usr60_rotor",
    "main",
    "report",
    "yaml",
]
