"""The cross-section dimensions the thesis does not give, each by name (thesis 3.1, 5.1.1, 5.3).

The thesis gives the motors' outer dimensions, tooth counts, piezo and polymer thicknesses and preloads, but
the radial profiles only as figures. Every other dimension of a preset is one of the :class:`Dimension`\\ s
below, on the mapping a preset file is read into: fitted to a measured constraint (Table 5.4 f_R-R, Table
3.4 C and k_eff, a rotor-shape criterion) or a recorded judgement. Setting one keeps the section consistent
(e.g. the teeth stay on the ring top when the ring thickens). A preset's ``calibration`` block names the
calibrated track's one scalar and the fitted dimensions re-solved with it (:func:`apply`).
"""

from __future__ import annotations

import copy
from dataclasses import dataclass
from typing import Callable

#: Piezo ring thickness [m] (0.5 mm, 3.1.1, 3.1.3) and the piezo-to-teeth gap of the symmetric stator
#: [m] (20 mil, 3.1.6).
PZT = 0.0005
GAP = 0.020 * 0.0254


def segment(data: dict, body: str, name: str) -> dict:
    """The radial segment ``name`` of ``body`` ("stator" or "rotor") in a preset mapping."""
    return next(s for s in data[body]["segments"] if s["name"] == name)


def _thickness(layer):
    return layer["z_top_m"] - layer["z_bottom_m"]


def _contact_inner(data):
    """The contact annulus starts where both the tooth tips and the polymer ring do."""
    tip_in = max(t["r_tip_in_m"] for t in data["stator"]["teeth"])
    data["contact"]["r_in_m"] = max(tip_in, data["rotor"]["polymer"]["r_in_m"])


# --------------------------------------------------------------------------------------------------
# USR60 / mock Shinsei stator (3.1.1): flange, thick ring with the piezo beneath, trapezoidal teeth
# --------------------------------------------------------------------------------------------------
def set_shinsei_ring(data, r_p=None, h=None, tooth_h=None):
    """Ring inner radius r_p (= piezo inner radius = tooth base inner radius = flange outer radius), ring
    thickness h (substrate symmetric about z = 0, flange flush with the underside) and tooth height ``tooth_h``
    (trapezoid base on the ring top, radii unchanged) [m]."""
    st = data["stator"]
    ring, flange = segment(data, "stator", "ring"), segment(data, "stator", "flange")
    sub, pz = ring["layers"][0], ring["layers"][1]
    t = st["teeth"][0]
    h = _thickness(sub) if h is None else h
    r_p = ring["r_in_m"] if r_p is None else r_p
    tooth_h = t["z_tip_m"] - t["z_base_m"] if tooth_h is None else tooth_h
    t_f = _thickness(flange["layers"][0])
    sub["z_bottom_m"], sub["z_top_m"] = -h / 2, h / 2
    pz["z_bottom_m"], pz["z_top_m"] = -h / 2 - PZT, -h / 2
    flange["layers"][0]["z_bottom_m"], flange["layers"][0]["z_top_m"] = -h / 2, -h / 2 + t_f
    flange["r_out_m"] = ring["r_in_m"] = r_p
    t["z_base_m"], t["z_tip_m"] = h / 2, h / 2 + tooth_h
    t["r_base_in_m"] = r_p
    return data


def _set_shinsei_flange(data, t_f):
    layer = segment(data, "stator", "flange")["layers"][0]
    layer["z_top_m"] = layer["z_bottom_m"] + t_f


def _set_clamp(data, inner_segment, r):
    data["stator"]["rr_inner_m"] = r
    segment(data, "stator", "hub")["r_out_m"] = segment(data, "stator", inner_segment)["r_in_m"] = r


def _set_tip_inner(data, r):
    for t in data["stator"]["teeth"]:
        t["r_tip_in_m"] = r
    _contact_inner(data)


def _set_slits(data, w):
    for t in data["stator"]["teeth"]:
        t["slit_width_m"] = w


# --------------------------------------------------------------------------------------------------
# symmetric prototype stator (3.1.3): web, plate with a piezo ring on each face, rectangular teeth
# --------------------------------------------------------------------------------------------------
def set_symmetric_plate(data, r_pi=None, h=None, tooth_w=None, tooth_h=None):
    """Piezo inner radius r_pi (= web outer radius), plate thickness h, the radial width ``tooth_w`` of the
    rectangular teeth at the rim (the piezo rings end GAP inside them, 3.1.6) and their height ``tooth_h``
    on both faces [m]."""
    st = data["stator"]
    web, pp, pt = (segment(data, "stator", n) for n in ("web", "plate_piezo", "plate_teeth"))
    h = _thickness(pp["layers"][0]) if h is None else h
    if r_pi is not None:
        web["r_out_m"] = pp["r_in_m"] = r_pi
    if tooth_w is not None:
        r_ti = pt["r_out_m"] - tooth_w
        for t in st["teeth"]:
            t["r_base_in_m"] = t["r_tip_in_m"] = r_ti
        pp["r_out_m"] = pt["r_in_m"] = r_ti - GAP
        _contact_inner(data)
    for seg in (pp, pt):
        seg["layers"][0]["z_bottom_m"], seg["layers"][0]["z_top_m"] = -h / 2, h / 2
    pp["layers"][1]["z_bottom_m"], pp["layers"][1]["z_top_m"] = -h / 2 - PZT, -h / 2
    pp["layers"][2]["z_bottom_m"], pp["layers"][2]["z_top_m"] = h / 2, h / 2 + PZT
    for t in st["teeth"]:
        th = abs(t["z_tip_m"] - t["z_base_m"]) if tooth_h is None else tooth_h
        sgn = 1.0 if t["z_tip_m"] > t["z_base_m"] else -1.0
        t["z_base_m"] = sgn * h / 2
        t["z_tip_m"] = sgn * (h / 2 + th)
    return data


def _set_web(data, t_w):
    layer = segment(data, "stator", "web")["layers"][0]
    layer["z_bottom_m"], layer["z_top_m"] = -t_w / 2, t_w / 2


def copy_stator(to_data, from_data):
    """Give ``to_data`` the stator geometry (segments, teeth, clamp radius) of ``from_data``; electrodes, modal
    data and everything else stay (the one- and two-sided motors share their stator, 3.1.4)."""
    for k in ("segments", "teeth", "rr_inner_m"):
        to_data["stator"][k] = copy.deepcopy(from_data["stator"][k])
    _contact_inner(to_data)
    return to_data


# --------------------------------------------------------------------------------------------------
# rotors (3.1.5): hub, flange (and preload ridge), lip carrying the polymer
# --------------------------------------------------------------------------------------------------
def set_rotor_flange(data, t_f):
    """Rotor flange thickness [m] (inner and outer flange, symmetric about z = 0; hub/ridge bottoms follow; the
    lip keeps its protrusion below the flange underside, i.e. the lower lip height, 3.1.5)."""
    lip, fl = segment(data, "rotor", "lip"), segment(data, "rotor", "outer_flange")
    protrusion = -lip["z_bottom_m"] - _thickness(fl["layers"][0]) / 2
    for s in data["rotor"]["segments"]:
        if s["name"] == "lip":
            continue
        s["layers"][0]["z_bottom_m"] = -t_f / 2
        if s["name"] in ("inner_flange", "outer_flange"):
            s["layers"][0]["z_top_m"] = t_f / 2
    lip["z_bottom_m"] = -t_f / 2 - protrusion
    return data


def set_rotor_lip_width(data, w):
    """Rotor lip radial width [m] at fixed outer radius; flange, polymer ring and contact annulus follow."""
    lip, fl = segment(data, "rotor", "lip"), segment(data, "rotor", "outer_flange")
    lip["r_in_m"] = fl["r_out_m"] = data["rotor"]["polymer"]["r_in_m"] = lip["r_out_m"] - w
    _contact_inner(data)
    return data


def _lower_lip(data):
    lip, fl = segment(data, "rotor", "lip"), segment(data, "rotor", "outer_flange")
    return fl["layers"][0]["z_bottom_m"] - lip["z_bottom_m"]


def _set_lower_lip(data, d):
    lip, fl = segment(data, "rotor", "lip"), segment(data, "rotor", "outer_flange")
    lip["z_bottom_m"] = fl["layers"][0]["z_bottom_m"] - d


# --------------------------------------------------------------------------------------------------
# the registry
# --------------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class Dimension:
    """One dimension the thesis does not give.

    Attributes
    ----------
    name : str
    basis : str
        How its a-priori value is set: "fitted: <constraint>", "criterion: <rule>" or "judgement".
    get : callable
        ``get(mapping) -> value [m]``.
    set : callable
        ``set(mapping, value)``, keeping the section consistent (in place).
    """

    name: str
    basis: str
    get: Callable[[dict], float]
    set: Callable[[dict, float], object]


def _ring_h(d):
    return _thickness(segment(d, "stator", "ring")["layers"][0])


def _plate_h(d):
    return _thickness(segment(d, "stator", "plate_piezo")["layers"][0])


_ROTOR = (
    Dimension("rotor_flange_thickness", "criterion: thinnest flange whose B0,9 mode is lip-dominated (3.1.5)",
              lambda d: _thickness(segment(d, "rotor", "outer_flange")["layers"][0]), set_rotor_flange),
    Dimension("rotor_lip_width", "fitted: Table 5.4 rotor f_R-R",
              lambda d: segment(d, "rotor", "lip")["r_out_m"] - segment(d, "rotor", "lip")["r_in_m"],
              set_rotor_lip_width),
    Dimension("rotor_lower_lip", "judgement", _lower_lip, _set_lower_lip),
)

_SHINSEI = (
    Dimension("piezo_inner_radius", "fitted: Table 3.4 capacitance",
              lambda d: segment(d, "stator", "ring")["r_in_m"], lambda d, v: set_shinsei_ring(d, r_p=v)),
    Dimension("ring_thickness", "fitted: Table 5.4 stator f_R-R", _ring_h, lambda d, v: set_shinsei_ring(d, h=v)),
    Dimension("tooth_height", "fitted: Table 3.4 k_eff (tooth-stiffness corrected)",
              lambda d: d["stator"]["teeth"][0]["z_tip_m"] - d["stator"]["teeth"][0]["z_base_m"],
              lambda d, v: set_shinsei_ring(d, tooth_h=v)),
    Dimension("tooth_tip_inner_radius", "judgement", lambda d: d["stator"]["teeth"][0]["r_tip_in_m"], _set_tip_inner),
    Dimension("slit_width", "judgement", lambda d: d["stator"]["teeth"][0]["slit_width_m"], _set_slits),
    Dimension("flange_thickness", "judgement",
              lambda d: _thickness(segment(d, "stator", "flange")["layers"][0]), _set_shinsei_flange),
    Dimension("clamp_radius", "judgement", lambda d: d["stator"]["rr_inner_m"],
              lambda d, v: _set_clamp(d, "flange", v)),
)

_BIMORPH = (
    Dimension("piezo_inner_radius", "fitted: Table 3.4 capacitance",
              lambda d: segment(d, "stator", "plate_piezo")["r_in_m"], lambda d, v: set_symmetric_plate(d, r_pi=v)),
    Dimension("plate_thickness", "fitted: Table 5.4 stator f_R-R", _plate_h,
              lambda d, v: set_symmetric_plate(d, h=v)),
    Dimension("tooth_width", "fitted: Table 3.4 k_eff",
              lambda d: segment(d, "stator", "plate_teeth")["r_out_m"] - d["stator"]["teeth"][0]["r_tip_in_m"],
              lambda d, v: set_symmetric_plate(d, tooth_w=v)),
    Dimension("tooth_height", "judgement",
              lambda d: abs(d["stator"]["teeth"][0]["z_tip_m"] - d["stator"]["teeth"][0]["z_base_m"]),
              lambda d, v: set_symmetric_plate(d, tooth_h=v)),
    Dimension("slit_width", "judgement", lambda d: d["stator"]["teeth"][0]["slit_width_m"], _set_slits),
    Dimension("web_thickness", "judgement", lambda d: _thickness(segment(d, "stator", "web")["layers"][0]),
              _set_web),
    Dimension("clamp_radius", "judgement", lambda d: d["stator"]["rr_inner_m"], lambda d, v: _set_clamp(d, "web", v)),
)

#: the fitted dimensions re-solved when another one changes: (constraint, dimension) per stator layout
REFIT = {"shinsei": ("piezo_inner_radius", "ring_thickness"), "bimorph": ("piezo_inner_radius", "plate_thickness")}


def layout(data: dict) -> str:
    """The stator layout of a preset mapping: "shinsei" or "bimorph"."""
    return data["stator"]["electrodes"]["layout"]


def unknown_dimensions(data: dict) -> tuple[Dimension, ...]:
    """Every named dimension of a preset mapping: its stator layout's, then its rotor's."""
    return {"shinsei": _SHINSEI, "bimorph": _BIMORPH}[layout(data)] + _ROTOR


def dimension(data: dict, name: str) -> Dimension:
    for d in unknown_dimensions(data):
        if d.name == name:
            return d
    raise KeyError(f"no dimension {name!r}; known: {', '.join(d.name for d in unknown_dimensions(data))}")


def apply(data: dict, values: dict) -> dict:
    """A copy of the mapping with the named dimensions set, in the order given [m]."""
    out = copy.deepcopy(data)
    for name, value in values.items():
        dimension(out, name).set(out, float(value))
    return out
