"""Motor presets: human-editable YAML files (``physics/structure/presets/*.yaml``), loaded and validated.

A preset describes one motor: its stator cross-section with piezo rings and electrode layout, a rotor
cross-section template shared by its rotor array (one entry per lip height), the contact (preload, radii,
polymer), the (5.10) eigenvalue-update data and the drive band. Copy a file and edit it to define a new
motor; ``load_preset(path)`` accepts a path as well as a packaged name.

Validation names the offending field, e.g.
``PresetError: usr60.stator.segments[2].layers[0].z_top_m: must be > z_bottom_m (-0.0015)``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from importlib import resources
from pathlib import Path
from typing import Any

import yaml

from ..reference_data import measured_q_m, stator_admittance
from . import dimensions
from .cross_section import CrossSection, Layer, PiezoRing, Segment, Teeth, bimorph_layout, shinsei_layout
from .materials import IsotropicSolid, Piezoceramic, ViscoelasticPolymer, catalogue

INCH = 0.0254


class PresetError(ValueError):
    """A preset file is missing a field or holds an invalid value; the message names the field."""


# --------------------------------------------------------------------------------------------------
# validated reading
# --------------------------------------------------------------------------------------------------
class _Node:
    """A YAML mapping with its dotted path, for error messages."""

    def __init__(self, data: Any, path: str):
        if not isinstance(data, dict):
            raise PresetError(f"{path}: must be a mapping, got {type(data).__name__}")
        self.data = data
        self.path = path

    def _p(self, key) -> str:
        return f"{self.path}.{key}"

    def has(self, key) -> bool:
        return key in self.data and self.data[key] is not None

    def raw(self, key, default=...):
        if key not in self.data or self.data[key] is None:
            if default is ...:
                raise PresetError(f"{self._p(key)}: required field missing")
            return default
        return self.data[key]

    def num(self, key, default=..., *, positive=False, nonneg=False, lo=None, hi=None) -> float | None:
        v = self.raw(key, default)
        if v is None:
            return None
        if isinstance(v, bool) or not isinstance(v, int | float):
            raise PresetError(f"{self._p(key)}: must be a number, got {v!r}")
        v = float(v)
        if not math.isfinite(v):
            raise PresetError(f"{self._p(key)}: must be finite, got {v!r}")
        if positive and v <= 0:
            raise PresetError(f"{self._p(key)}: must be > 0, got {v!r}")
        if nonneg and v < 0:
            raise PresetError(f"{self._p(key)}: must be >= 0, got {v!r}")
        if lo is not None and v < lo:
            raise PresetError(f"{self._p(key)}: must be >= {lo}, got {v!r}")
        if hi is not None and v > hi:
            raise PresetError(f"{self._p(key)}: must be <= {hi}, got {v!r}")
        return v

    def int_(self, key, default=..., *, positive=False) -> int | None:
        v = self.raw(key, default)
        if v is None:
            return None
        if isinstance(v, bool) or not isinstance(v, int):
            raise PresetError(f"{self._p(key)}: must be an integer, got {v!r}")
        if positive and v <= 0:
            raise PresetError(f"{self._p(key)}: must be > 0, got {v!r}")
        return v

    def str_(self, key, default=..., *, choices=None) -> str | None:
        v = self.raw(key, default)
        if v is None:
            return None
        if not isinstance(v, str):
            raise PresetError(f"{self._p(key)}: must be a string, got {v!r}")
        if choices is not None and v not in choices:
            raise PresetError(f"{self._p(key)}: must be one of {', '.join(choices)}; got {v!r}")
        return v

    def bool_(self, key, default=...) -> bool:
        v = self.raw(key, default)
        if not isinstance(v, bool):
            raise PresetError(f"{self._p(key)}: must be true or false, got {v!r}")
        return v

    def node(self, key, default=...) -> _Node | None:
        v = self.raw(key, default)
        if v is None:
            return None
        return _Node(v, self._p(key))

    def nodes(self, key, default=...) -> list[_Node]:
        v = self.raw(key, default)
        if v is None:
            return []
        if not isinstance(v, list):
            raise PresetError(f"{self._p(key)}: must be a list, got {type(v).__name__}")
        return [_Node(item, f"{self._p(key)}[{i}]") for i, item in enumerate(v)]

    def material(self, key, kinds) -> str:
        name = self.str_(key)
        cat = catalogue()
        if name not in cat:
            raise PresetError(f"{self._p(key)}: unknown material {name!r}; known: {', '.join(sorted(cat))}")
        if not isinstance(cat[name], kinds):
            raise PresetError(
                f"{self._p(key)}: material {name!r} is a {type(cat[name]).__name__}, not allowed here"
            )
        return name


# --------------------------------------------------------------------------------------------------
# preset objects
# --------------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class ModalUpdate:
    """Eigenvalue-update data (5.10) of one body at the reference temperature ``t_ref``.

    f_ideal [Hz], delta_f [Hz] (non-ideal split, applied only when ideal=False), mode_rotation [rad]
    (electrodes shifted by Δθ, stator only, applied only when ideal=False), temp_coeff [1/K]: relative
    frequency change per K about t_ref (temperature hook), mode_index: force the RR mode (None = automatic),
    admittance: the Table 3.4 row key whose measured Q_m damps the stator's modes (stator only; None for a
    rotor, whose damping comes from its materials).
    """

    f_ideal: float
    delta_f: float
    mode_rotation: float
    temp_coeff: float
    t_ref: float
    source: str
    mode_index: int | None = None
    admittance: str | None = None

    def frequencies(self, temperature: float, ideal: bool) -> tuple[float, float]:
        """(f_c, f_s) [Hz] of modes c and s: f_ideal(T) ± Δf(T)/2 (c is the higher mode)."""
        scale = 1.0 + self.temp_coeff * (temperature - self.t_ref)
        f = self.f_ideal * scale
        df = 0.0 if ideal else self.delta_f * scale
        return f + 0.5 * df, f - 0.5 * df


@dataclass(frozen=True)
class RotorSpec:
    """One rotor of a motor's array."""

    key: str
    lip_height: float  # [m], not including polymer
    polymer_material: str
    mu: float
    modal: ModalUpdate
    section: CrossSection
    f_fem: float | None  # thesis FEM B0,9 frequency [Hz] (20 C), None if the thesis gives none
    f_rr_thesis: float | None  # thesis Rayleigh-Ritz frequency [Hz] (Table 5.4) if given
    lowest_stable_hz: float | None  # lowest stable drive frequency (4.1), a driver protection input
    notes: str = ""


@dataclass(frozen=True)
class Preset:
    """A loaded, validated motor preset with one selected rotor (see ``with_rotor``)."""

    name: str
    description: str
    n_waves: int
    two_sided: bool
    stator_section: CrossSection
    stator_modal: ModalUpdate
    stator_f_rr_thesis: float | None
    piezo_material: str
    rotors: tuple[RotorSpec, ...]
    rotor_key: str
    preload: float
    contact_r: tuple[float, float]
    polymer_thickness: float
    polymer_temperature_offset: float
    drive_band: tuple[float, float]
    n_w: int
    n_inplane: int
    source: str = ""
    track: str = "calibrated"
    raw: dict = field(default_factory=dict, compare=False, hash=False, repr=False)

    @property
    def rotor(self) -> RotorSpec:
        for r in self.rotors:
            if r.key == self.rotor_key:
                return r
        raise KeyError(self.rotor_key)

    @property
    def rotor_keys(self) -> tuple[str, ...]:
        return tuple(r.key for r in self.rotors)

    def with_rotor(self, key: str) -> Preset:
        key = _rotor_key(key)
        if key not in self.rotor_keys:
            raise PresetError(f"{self.name}: unknown rotor {key!r}; available: {', '.join(self.rotor_keys)}")
        return replace(self, rotor_key=key)


def _rotor_key(key) -> str:
    if isinstance(key, float):
        return f"{key:.3f}"
    return str(key)


# --------------------------------------------------------------------------------------------------
# parsing
# --------------------------------------------------------------------------------------------------
def _layers(seg: _Node, kinds) -> tuple[Layer, ...]:
    out = []
    for ln in seg.nodes("layers"):
        mat = ln.material("material", kinds)
        zb = ln.num("z_bottom_m")
        zt = ln.num("z_top_m")
        if zt <= zb:
            raise PresetError(f"{ln.path}.z_top_m: must be > z_bottom_m ({zb!r}), got {zt!r}")
        out.append(Layer(mat, zb, zt, ln.str_("piezo_ring", None)))
    if not out:
        raise PresetError(f"{seg.path}.layers: at least one layer required")
    srt = sorted(out, key=lambda x: x.z_bottom)
    for i in range(1, len(srt)):
        if srt[i].z_bottom < srt[i - 1].z_top - 1e-12:
            raise PresetError(
                f"{seg.path}.layers: layers overlap in z ({srt[i - 1].z_bottom}..{srt[i - 1].z_top} and "
                f"{srt[i].z_bottom}..{srt[i].z_top})"
            )
    return tuple(out)


def _segments(body: _Node, kinds, lip: tuple[str, float, _Node] | None = None) -> tuple[Segment, ...]:
    segs = []
    for sn in body.nodes("segments"):
        name = sn.str_("name")
        r_in = sn.num("r_in_m", positive=True)
        r_out = sn.num("r_out_m", positive=True)
        if r_out <= r_in:
            raise PresetError(f"{sn.path}.r_out_m: must be > r_in_m ({r_in!r}), got {r_out!r}")
        if lip is not None and name == lip[0]:
            # rotor lip: one metal layer from z_bottom_m up by the rotor's lip height
            mat = sn.material("material", kinds)
            zb = sn.num("z_bottom_m")
            layers = (Layer(mat, zb, zb + lip[1]),)
        else:
            layers = _layers(sn, kinds)
        segs.append(Segment(name, r_in, r_out, layers))
    if not segs:
        raise PresetError(f"{body.path}.segments: at least one segment required")
    for i in range(1, len(segs)):
        if segs[i].r_in < segs[i - 1].r_out - 1e-12:
            raise PresetError(
                f"{body.path}.segments[{i}].r_in_m: must be >= r_out_m of segments[{i - 1}] "
                f"({segs[i - 1].r_out!r}); segments must be sorted and not overlap, got {segs[i].r_in!r}"
            )
    return tuple(segs)


def _teeth(body: _Node) -> tuple[Teeth, ...]:
    out = []
    for tn in body.nodes("teeth", None):
        t = Teeth(
            count=tn.int_("count", positive=True),
            material=tn.material("material", (IsotropicSolid,)),
            z_base=tn.num("z_base_m"),
            z_tip=tn.num("z_tip_m"),
            r_base_in=tn.num("r_base_in_m", positive=True),
            r_base_out=tn.num("r_base_out_m", positive=True),
            r_tip_in=tn.num("r_tip_in_m", positive=True),
            r_tip_out=tn.num("r_tip_out_m", positive=True),
            slit_width=tn.num("slit_width_m", nonneg=True),
        )
        if t.z_tip == t.z_base:
            raise PresetError(f"{tn.path}.z_tip_m: must differ from z_base_m")
        if t.r_base_out <= t.r_base_in:
            raise PresetError(f"{tn.path}.r_base_out_m: must be > r_base_in_m")
        if t.r_tip_out <= t.r_tip_in:
            raise PresetError(f"{tn.path}.r_tip_out_m: must be > r_tip_in_m")
        if t.count * t.slit_width >= 2 * math.pi * min(t.r_base_in, t.r_tip_in):
            raise PresetError(
                f"{tn.path}.slit_width_m: slits wider than the circumference at the inner radius"
            )
        out.append(t)
    return tuple(out)


def _modal(mn: _Node, t_ref: float, n_waves: int) -> ModalUpdate:
    # Δθ given as a fraction of the wavelength λ = 2π/N (Table 3.5 quotes λ/32, 3λ/32, λ/16)
    rot = mn.num("mode_rotation_wavelengths", nonneg=True, hi=0.25) * 2.0 * math.pi / n_waves
    return ModalUpdate(
        f_ideal=mn.num("f_ideal_hz", positive=True),
        delta_f=mn.num("delta_f_hz", nonneg=True),
        mode_rotation=rot,
        temp_coeff=mn.num("temp_coeff_per_k", lo=-0.01, hi=0.01),
        t_ref=t_ref,
        source=mn.str_("source"),
        mode_index=mn.int_("mode_index", None),
        admittance=_admittance_row(mn),
    )


def _admittance_row(mn: _Node) -> str:
    """The Table 3.4 row key of ``admittance`` (required for a stator: its measured Q_m is its damping)."""
    key = mn.str_("admittance")
    try:
        measured_q_m(key)
    except KeyError:
        rows = sorted({r["stator"] for r in stator_admittance() if r["q_m"]})
        raise PresetError(f"{mn.path}.admittance: no Table 3.4 row with a Q_m named {key!r}; "
                          f"rows with one: {', '.join(rows)}") from None
    return key


TRACKS = ("calibrated", "a_priori")


def calibrated_mapping(data: dict, name: str) -> dict:
    """The mapping with its ``calibration`` block applied (:mod:`.dimensions`): the family's one geometric
    scalar and the fitted dimensions re-solved with it."""
    cal = _Node(data["calibration"], f"{name}.calibration")
    try:
        scalar = dimensions.dimension(data, cal.str_("dimension"))
        refit = cal.node("refit")
        values = {scalar.name: cal.num("value_m", positive=True)}
        for key in refit.data:
            dimensions.dimension(data, key)
            values[key] = refit.num(key, positive=True)
    except KeyError as exc:
        raise PresetError(f"{cal.path}: {exc.args[0]}") from None
    cal.str_("row")
    return dimensions.apply(data, values)


def parse_preset(data: dict, name: str, source: str = "", rotor: str | float | None = None,
                 track: str = "calibrated") -> Preset:
    """Validate a preset mapping (as read from YAML) and build a ``Preset``.

    ``track``: "calibrated" (default, for emulation) applies the mapping's ``calibration`` block when it has
    one; "a_priori" takes the sections as written (every dimension from constraints and judgement).
    """
    if track not in TRACKS:
        raise PresetError(f"{name}: track must be one of {', '.join(TRACKS)}, got {track!r}")
    raw_data = data
    if track == "calibrated" and data.get("calibration") is not None:
        parse_preset(data, name, source, rotor, "a_priori")  # the sections as written must be valid themselves
        data = calibrated_mapping(data, name)
    root = _Node(data, name)
    schema = root.str_("schema")
    if schema != "twm-motor-preset/1":
        raise PresetError(f"{name}.schema: must be 'twm-motor-preset/1', got {schema!r}")
    n_waves = root.int_("n_waves", positive=True)
    two_sided = root.bool_("two_sided")
    t_ref = root.num("reference_temperature_k", positive=True)
    rr = root.node("rayleigh_ritz")
    n_w = rr.int_("n_out_of_plane", positive=True)
    n_in = rr.int_("n_in_plane", positive=True)
    if n_in > n_w:
        raise PresetError(f"{rr.path}.n_in_plane: must be <= n_out_of_plane")

    # ---- stator ---------------------------------------------------------------------------------
    st = root.node("stator")
    solid_or_piezo = (IsotropicSolid, Piezoceramic)
    segs = _segments(st, solid_or_piezo)
    teeth = _teeth(st)
    rings = []
    for pn in st.nodes("piezo_rings"):
        pol = pn.int_("poling")
        if pol not in (-1, 1):
            raise PresetError(f"{pn.path}.poling: must be +1 or -1, got {pol!r}")
        rings.append(PiezoRing(pn.str_("name"), pol, pn.str_("electrode_face", choices=("top", "bottom"))))
    ring_names = {p.name for p in rings}
    piezo_mats = set()
    for i, s in enumerate(segs):
        for j, lay in enumerate(s.layers):
            mat = catalogue()[lay.material]
            p = f"{st.path}.segments[{i}].layers[{j}]"
            if isinstance(mat, Piezoceramic):
                if lay.piezo_ring not in ring_names:
                    raise PresetError(
                        f"{p}.piezo_ring: piezo layer must name one of piezo_rings {sorted(ring_names)}"
                    )
                piezo_mats.add(lay.material)
            elif lay.piezo_ring is not None:
                raise PresetError(f"{p}.piezo_ring: only piezoceramic layers can be electroded")
    if len(piezo_mats) != 1:
        raise PresetError(
            f"{st.path}.segments: exactly one piezoceramic material required, got {sorted(piezo_mats)}"
        )
    en = st.node("electrodes")
    layout = en.str_("layout", choices=("shinsei", "bimorph"))
    etch = en.num("etch_line_width_m", nonneg=True)
    if layout == "shinsei":
        ring = en.str_("ring")
        if ring not in ring_names:
            raise PresetError(f"{en.path}.ring: must be one of {sorted(ring_names)}, got {ring!r}")
        electrodes = shinsei_layout(n_waves, ring, en.int_("sectors_per_array", positive=True), etch)
    else:
        lower, upper = en.str_("lower_ring"), en.str_("upper_ring")
        for k, v in (("lower_ring", lower), ("upper_ring", upper)):
            if v not in ring_names:
                raise PresetError(f"{en.path}.{k}: must be one of {sorted(ring_names)}, got {v!r}")
        electrodes = bimorph_layout(
            n_waves, lower, upper, en.int_("sensor_sector", None), en.int_("disconnected_sector", None), etch
        )
    rr_inner = st.num("rr_inner_m", positive=True)
    if not (segs[0].r_in <= rr_inner < segs[-1].r_out):
        raise PresetError(f"{st.path}.rr_inner_m: must lie within the stator's segments")
    tips = [t for t in teeth if t.z_tip > t.z_base]
    if not tips:
        raise PresetError(f"{st.path}.teeth: the stator needs upward-pointing teeth (z_tip_m > z_base_m)")
    top = max(tips, key=lambda t: t.z_tip)
    stator = CrossSection(
        segs, teeth, rr_inner, "clamped-free", top.z_tip, top.tip_range, tuple(rings), electrodes
    )
    stator_modal = _modal(st.node("modal"), t_ref, n_waves)

    # ---- rotors ---------------------------------------------------------------------------------
    rt = root.node("rotor")
    lip_name = rt.str_("lip_segment")
    pol = rt.node("polymer")
    t_poly = pol.num("thickness_m", positive=True)
    p_rin = pol.num("r_in_m", positive=True)
    p_rout = pol.num("r_out_m", positive=True)
    if p_rout <= p_rin:
        raise PresetError(f"{pol.path}.r_out_m: must be > r_in_m")
    rotor_tc = rt.num("temp_coeff_per_k", lo=-0.01, hi=0.01)
    if lip_name not in [s.str_("name") for s in rt.nodes("segments")]:
        raise PresetError(f"{rt.path}.lip_segment: no segment named {lip_name!r}")
    rotors = []
    arr = root.raw("rotors")
    if not isinstance(arr, dict) or not arr:
        raise PresetError(f"{name}.rotors: must be a non-empty mapping of rotor name -> entry")
    for key, _ in arr.items():
        rn = _Node(arr[key], f"{name}.rotors.{key}")
        lip = rn.num("lip_height_in", positive=True) * INCH
        rsegs = _segments(rt, (IsotropicSolid,), (lip_name, lip, None))
        lip_seg = next(s for s in rsegs if s.name == lip_name)
        z_lb = lip_seg.layers[0].z_bottom
        if not (lip_seg.r_in - 1e-12 <= p_rin and p_rout <= lip_seg.r_out + 1e-12):
            raise PresetError(f"{pol.path}: polymer ring must lie under the lip segment")
        pmat = rn.material("polymer_material", (ViscoelasticPolymer,))
        # polymer layer under the lip: its own radial segment(s) so that its extent is exact
        poly = Layer(pmat, z_lb - t_poly, z_lb)
        rsegs = _split_for_polymer(rsegs, lip_name, p_rin, p_rout, poly)
        section = CrossSection(rsegs, (), rsegs[0].r_in, "free-free", z_lb - t_poly, (p_rin, p_rout))
        modal = ModalUpdate(
            f_ideal=rn.num("f_ideal_hz", positive=True),
            delta_f=rn.num("delta_f_hz", nonneg=True),
            mode_rotation=0.0,
            temp_coeff=rotor_tc,
            t_ref=t_ref,
            source=rn.str_("source"),
            mode_index=rn.int_("mode_index", None),
        )
        rotors.append(
            RotorSpec(
                key=str(key),
                lip_height=lip,
                polymer_material=pmat,
                mu=rn.num("friction_coefficient", positive=True, hi=2.0),
                modal=modal,
                section=section,
                f_fem=rn.num("f_fem_hz", None, positive=True),
                f_rr_thesis=rn.num("f_rr_thesis_hz", None, positive=True),
                lowest_stable_hz=rn.num("lowest_stable_hz", None, positive=True),
                notes=rn.str_("notes", ""),
            )
        )
        if section.contact_z >= 0:
            raise PresetError(f"{rt.path}.segments: the rotor's polymer face must lie below z = 0 (z_c < 0)")

    # ---- contact / drive ------------------------------------------------------------------------
    cn = root.node("contact")
    preload = cn.num("preload_n", positive=True)
    c_in, c_out = cn.num("r_in_m", positive=True), cn.num("r_out_m", positive=True)
    if c_out <= c_in:
        raise PresetError(f"{cn.path}.r_out_m: must be > r_in_m")
    lo = max(stator.contact_r[0], p_rin)
    hi = min(stator.contact_r[1], p_rout)
    if c_in < lo - 1e-9 or c_out > hi + 1e-9:
        raise PresetError(
            f"{cn.path}: contact annulus {c_in}..{c_out} m must lie within both the tooth tips "
            f"{stator.contact_r} and the polymer ring ({p_rin}, {p_rout})"
        )
    dn = root.node("drive")
    band = dn.raw("band_hz")
    if not (isinstance(band, list) and len(band) == 2 and all(isinstance(x, int | float) for x in band)):
        raise PresetError(f"{dn.path}.band_hz: must be a list [f_min, f_max] in Hz")
    if not 0 < band[0] < band[1]:
        raise PresetError(f"{dn.path}.band_hz: need 0 < f_min < f_max, got {band!r}")
    default_rotor = _rotor_key(root.raw("default_rotor"))
    keys = [r.key for r in rotors]
    if default_rotor not in keys:
        raise PresetError(f"{name}.default_rotor: must be one of {keys}, got {default_rotor!r}")
    sel = default_rotor if rotor is None else _rotor_key(rotor)
    if sel not in keys:
        raise PresetError(f"{name}: unknown rotor {sel!r}; available: {', '.join(keys)}")
    return Preset(
        name=root.str_("name"),
        description=root.str_("description"),
        n_waves=n_waves,
        two_sided=two_sided,
        stator_section=stator,
        stator_modal=stator_modal,
        stator_f_rr_thesis=st.node("modal").num("f_rr_thesis_hz", None, positive=True),
        piezo_material=piezo_mats.pop(),
        rotors=tuple(rotors),
        rotor_key=sel,
        preload=preload,
        contact_r=(c_in, c_out),
        polymer_thickness=t_poly,
        polymer_temperature_offset=cn.num("polymer_temperature_offset_k"),
        drive_band=(float(band[0]), float(band[1])),
        n_w=n_w,
        n_inplane=n_in,
        source=source,
        track=track,
        raw=raw_data,
    )


def _split_for_polymer(segs, lip_name, p_in, p_out, poly: Layer) -> tuple[Segment, ...]:
    out = []
    for s in segs:
        if s.name != lip_name:
            out.append(s)
            continue
        cuts = sorted({s.r_in, s.r_out, max(s.r_in, p_in), min(s.r_out, p_out)})
        for a, b in zip(cuts[:-1], cuts[1:], strict=True):
            if b - a <= 1e-12:
                continue
            layers = s.layers + ((poly,) if a >= p_in - 1e-12 and b <= p_out + 1e-12 else ())
            out.append(Segment(s.name, a, b, layers))
    return tuple(out)


# --------------------------------------------------------------------------------------------------
# files
# --------------------------------------------------------------------------------------------------
def list_presets() -> list[str]:
    """Names of the packaged presets."""
    d = resources.files("twm_model.physics.structure").joinpath("presets")
    return sorted(p.name[:-5] for p in d.iterdir() if p.name.endswith(".yaml"))


def _read(name_or_path: str | Path) -> tuple[dict, str, str]:
    p = Path(name_or_path)
    if p.suffix in (".yaml", ".yml") or p.exists():
        text = p.read_text(encoding="utf-8")
        label, src = p.stem, str(p)
    else:
        res = resources.files("twm_model.physics.structure").joinpath("presets", f"{name_or_path}.yaml")
        if not res.is_file():
            raise PresetError(
                f"unknown preset {name_or_path!r}; packaged presets: {', '.join(list_presets())}"
            )
        text = res.read_text(encoding="utf-8")
        label, src = str(name_or_path), f"package:presets/{name_or_path}.yaml"
    try:
        data = yaml.load(text, Loader=yaml.CSafeLoader)  # libyaml: ~10x faster than the pure-Python loader
    except yaml.YAMLError as exc:
        raise PresetError(f"{label}: not valid YAML: {exc}") from exc
    if not isinstance(data, dict):
        raise PresetError(f"{label}: top level must be a mapping")
    return data, label, src


def load_preset(name_or_path: str | Path, rotor: str | float | None = None, track: str = "calibrated") -> Preset:
    """Load and validate a preset by packaged name (``"usr60"``) or YAML path; select ``rotor``
    (a key of its ``rotors:`` mapping such as ``"0.125"`` or ``"nom"``; default: the preset's default) and the
    geometry ``track`` (:func:`parse_preset`)."""
    data, label, src = _read(name_or_path)
    return parse_preset(data, label, src, rotor, track)


def preset_mapping(preset: Preset) -> dict:
    """The YAML mapping a loaded preset was read from, with the sections other modules own
    (e.g. ``thermal``, read by :func:`.thermal.load_parameters`)."""
    source = preset.source
    data, _, _ = _read(source if not source.startswith("package:") else preset.name)
    return data
