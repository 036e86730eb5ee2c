"""``build_motor``: the linear half of the physics core, per the Ia → Ib contract of DESIGN.md.

From a preset it builds the Rayleigh-Ritz models of stator and rotor (2.2.1, 5.1.1), reduces each to its
B0,N pair (2.56)–(2.61), updates the eigenvalues with (5.10), and returns a frozen ``Motor``.

Sign conventions (DESIGN.md): mode c is w = W cos Nθ, u = U cos Nθ, v = V sin Nθ; mode s is the same shape
rotated by +π/(2N) (w = W sin Nθ, v = −V cos Nθ). W is made positive at the middle of the contact annulus.
Arrays: A couples to mode c (polarity oriented so that Re Θ̃_cA > 0), B to mode s; B's polarity is oriented
so that V_B = i·V_A (B leading A by 90°, phase_b = +π/2) forces (Θ̃ V) ∝ (1, +i), i.e. an ideal backward
wave (Z_c = A, Z_s = +iA) travelling toward −θ, which turns the rotor toward +θ: positive speed.

Units: modal coordinates z [m kg^½] (mass-normalised shapes [kg^−½]); λ [rad²/s²]; Θ̃ = V_sᵀΘ [N/V per
kg^½, i.e. the modal force per volt on the mass-normalised coordinate]; C_p [F].
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from functools import lru_cache
from pathlib import Path

import numpy as np
from scipy.optimize import brentq

from ..reference_data import measured_q_m
from . import admittance
from .cross_section import CrossSection
from .materials import T_REF, IsotropicSolid, Piezoceramic, ViscoelasticPolymer, get_material
from .presets import Preset, load_preset
from .rayleigh_ritz import (
    Assembly,
    assemble,
    coupling,
    mass_matrix,
    radial_shapes,
    solve_modes,
    stiffness_by_material,
    stiffness_matrix,
)

#: reference operating point at which the (real) mode shapes are computed
_REF_DRIVE = 150.0


def _ro(a):
    a = np.asarray(a)
    a.setflags(write=False)
    return a


# --------------------------------------------------------------------------------------------------
# body models
# --------------------------------------------------------------------------------------------------
def _elastic_of(drive_voltage: float, temperature: float, omega: float, polymer_temperature: float):
    def f(name):
        m = get_material(name)
        if isinstance(m, Piezoceramic):
            return m.constants(drive_voltage, temperature).elastic
        if isinstance(m, ViscoelasticPolymer):
            return m.as_solid(omega, polymer_temperature).elastic()
        return m.elastic(temperature)

    return f


def _density(name: str) -> float:
    return get_material(name).density


@dataclass(frozen=True)
class _Modes:
    asm: Assembly
    omega2: np.ndarray  # real eigenvalues of the first modes
    vectors: np.ndarray
    index: int  # the retained B0,N mode
    vec: np.ndarray  # its mass-normalised eigenvector, W > 0 at mid contact


def _contact_fraction(asm: Assembly, vec: np.ndarray, section: CrossSection) -> float:
    r = np.linspace(asm.basis.a, asm.basis.b, 400)
    W, _, _ = radial_shapes(asm, vec, r)
    rc = np.array([0.5 * sum(section.contact_r)])
    Wc, _, _ = radial_shapes(asm, vec, rc)
    peak = float(np.max(np.abs(W)))
    return float(abs(Wc[0]) / peak) if peak > 0.0 else 0.0


@lru_cache(maxsize=64)
def _modes(section: CrossSection, n_waves: int, n_w: int, n_in: int, forced: int | None) -> _Modes:
    """Real eigen-solution of a body at the reference operating point (cached per geometry)."""
    asm = assemble(section, n_waves, n_w, n_in)
    M = mass_matrix(asm, _density)
    K = stiffness_matrix(asm, _elastic_of(_REF_DRIVE, T_REF, 2 * math.pi * 40e3, 313.15)).real
    sol = solve_modes(K, M, n_modes=8)
    if forced is not None:
        idx = forced
    else:
        # B0,N: the lowest mode whose out-of-plane amplitude at the contact surface is >= half the body's
        # maximum (the tooth ring / rotor lip moves as an antinode, no nodal circle through the contact)
        idx = next(
            (
                i
                for i in range(sol.vectors.shape[1])
                if _contact_fraction(asm, sol.vectors[:, i], section) >= 0.5
            ),
            0,
        )
    vec = sol.vectors[:, idx].copy()
    Wc, _, _ = radial_shapes(asm, vec, np.array([0.5 * sum(section.contact_r)]))
    if Wc[0] < 0:
        vec = -vec
    return _Modes(asm, sol.omega2, sol.vectors, idx, _ro(vec))


@dataclass(frozen=True)
class BodyModel:
    """Reduced modal model of one body (stator or rotor): modes c and s.

    Attributes
    ----------
    lam : (2,) complex updated eigenvalues of modes c, s (5.10) [rad²/s²] (Im λ carries the loss).
    lam_rr : complex Rayleigh-Ritz eigenvalue before the update;  f_rr : Re(√λ_rr)/2π [Hz].
    f_target : (f_c, f_s) [Hz] used in (5.10);  contact_z : z of the contact surface [m].
    mode_index : index of the retained mode among the body's N-harmonic modes (0 = lowest).
    mode_frequencies : real RR frequencies of the first N-harmonic modes [Hz] (diagnostic).
    """

    n_waves: int
    lam: np.ndarray
    lam_rr: complex
    f_rr: float
    f_target: tuple[float, float]
    contact_z: float
    mode_index: int
    mode_frequencies: np.ndarray
    _asm: Assembly = field(repr=False, compare=False)
    _vec: np.ndarray = field(repr=False, compare=False)

    def shapes(self, r) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Mid-plane radial functions (W, U, V) of mode c at radii r [m], mass-normalised [kg^−½]."""
        r = np.atleast_1d(np.asarray(r, float))
        return radial_shapes(self._asm, self._vec, r)

    def surface(self, r) -> tuple[np.ndarray, np.ndarray]:
        """(W(r), Vt(r)) at the contact surface for mode c [kg^−½]: Vt = V + z_c N W / r (2.16)."""
        W, _, V = self.shapes(r)
        r = np.atleast_1d(np.asarray(r, float))
        return W, V + self.contact_z * self.n_waves * W / r

    @property
    def omega(self) -> np.ndarray:
        """Updated undamped natural angular frequencies √Re λ of modes c, s [rad/s]."""
        return np.sqrt(self.lam.real)

    @property
    def loss_factor(self) -> np.ndarray:
        """Modal loss factor Im λ / Re λ (≈ 1/Q of the mode; ζ = η/2)."""
        return self.lam.imag / self.lam.real


@dataclass(frozen=True)
class StatorModel(BodyModel):
    """Stator: BodyModel plus electromechanical coupling.

    theta : (2, 2) complex Θ̃ (rows modes c, s; columns arrays A, B) [N V⁻¹ kg^−½], incl. Δθ when non-ideal.
    cp : (2,) complex clamped capacitances (2.34) of arrays A, B [F].
    theta_sensor, c_sensor : (2,) coupling and clamped capacitance of the sensor electrode, or None.
    electrode_area : (2,) active electrode area of A, B [m²] (etch lines removed).
    a_polarity_flipped, b_polarity_flipped : whether A's / B's sector polarities were negated (labelling
    convention: Re Θ̃_cA > 0 and Θ̃_sB = +Θ̃_cA, so that V_B = iV_A drives the backward wave, i.e. positive
    speed).
    """

    theta: np.ndarray = None
    cp: np.ndarray = None
    theta_sensor: np.ndarray | None = None
    c_sensor: complex | None = None
    electrode_area: np.ndarray = None
    b_polarity_flipped: bool = False
    a_polarity_flipped: bool = False
    damping: str = "measured"
    material_loss: dict = None


@dataclass(frozen=True)
class Contact:
    """Stator-rotor interface (2.8). Radii [m], preload [N], polymer thickness [m], moduli [Pa] at the
    reference drive frequency ``omega_ref`` [rad/s] and ``polymer_temperature`` [K]."""

    r_in: float
    r_out: float
    preload: float
    mu: float
    thickness: float
    E: complex
    G: complex
    nu: float
    alpha: float
    omega_ref: float
    polymer_temperature: float
    polymer: ViscoelasticPolymer = field(repr=False)

    def moduli(self, omega: float, polymer_temperature: float | None = None) -> tuple[complex, complex]:
        """Complex (E, G) at ``omega`` [rad/s] and polymer temperature [K] (default: this contact's)."""
        t = self.polymer_temperature if polymer_temperature is None else polymer_temperature
        return self.polymer.moduli(omega, t)

    def springs(self, omega: float, polymer_temperature: float | None = None):
        """(k_n [N/m³], c_n [N s/m³], k_t, c_t) per unit contact area at drive ``omega`` (2.8)."""
        t = self.polymer_temperature if polymer_temperature is None else polymer_temperature
        return self.polymer.springs(omega, self.thickness, t)


@dataclass(frozen=True)
class Motor:
    """Everything the nonlinear model (Ib) needs; see DESIGN.md "Physics-core contract".

    rotor_inertia [kg m²]: rigid-body inertia of the part that rotates (one-sided: the rotor body;
    two-sided: the stator, which is the rotating element of that motor, 3.1.4); shafts, springs and bearings
    are not modelled. rotor_mass [kg]: one rotor body (its axial DOF h_r, (2.39)).
    """

    name: str
    rotor_key: str
    n_waves: int
    two_sided: bool
    stator: StatorModel
    rotor: BodyModel
    contact: Contact
    rotor_inertia: float
    rotor_mass: float
    drive_voltage: float
    temperature: float
    ideal: bool
    drive_band: tuple[float, float]
    lowest_stable_hz: float | None
    info: dict = field(repr=False, compare=False)

    def sensor_voltage(self, z_stator) -> complex | None:
        return sensor_voltage(self.stator, z_stator)


def sensor_voltage(stator: StatorModel, z_stator) -> complex | None:
    """Open-circuit sensor-electrode voltage from (2.61) with q = 0: V = −Θ̃_sensorᵀ Z / C_sensor [V].

    ``z_stator`` : (2,) complex modal amplitudes (Z_c, Z_s) [m kg^½]. Returns None without a sensor.
    """
    if stator.theta_sensor is None:
        return None
    z = np.asarray(z_stator)
    return complex(-(stator.theta_sensor @ z) / stator.c_sensor)


# --------------------------------------------------------------------------------------------------
# stator electromechanics
# --------------------------------------------------------------------------------------------------
def _array_coupling(asm, section, connection, e31, eps_s, shift, vec):
    lay = section.electrodes
    secs = lay.of(connection)
    if not secs:
        return None
    th_c = np.zeros(asm.basis.n_dof, complex)
    th_s = np.zeros(asm.basis.n_dof, complex)
    area = 0.0
    cp = 0.0
    for ring in sorted({s.ring for s in secs}):
        ring_secs = tuple(s for s in secs if s.ring == ring)
        tc, ts, a = coupling(asm, ring, ring_secs, section.ring(ring).field_sign, e31, shift)
        th_c += tc
        th_s += ts
        area += a
        cp += eps_s * a / asm.piezo[ring][1]
    return th_c, th_s, area, cp


def stator_electromechanics(preset: Preset, drive_voltage: float, temperature: float, shift: float):
    """Full-DOF Θ columns, areas and clamped capacitances of arrays A, B and the sensor.

    Returns dict with 'A', 'B', 'sensor' -> (theta_c (n,), theta_s (n,), area, cp) (sensor may be None) and
    'a_sign', 'b_sign' (+1/−1: polarity orientation of A and B, decided at Δθ = 0).
    """
    sec = preset.stator_section
    m = _modes(sec, preset.n_waves, preset.n_w, preset.n_inplane, preset.stator_modal.mode_index)
    pc = get_material(preset.piezo_material).constants(drive_voltage, temperature)
    out = {}
    for conn in ("A", "B", "sensor"):
        out[conn] = _array_coupling(m.asm, sec, conn, pc.e31, pc.eps33S, shift, m.vec)
    # orientation at Δθ = 0 (a labelling convention of the sector polarities): A such that Re Θ̃_cA > 0,
    # then B such that Θ̃_sB = +Θ̃_cA, so that V_B = i V_A (phase_b = +π/2) drives the backward wave
    # (Θ̃V ∝ (1, +i)), which turns the rotor toward +θ: positive speed (DESIGN.md, DriveCommand)
    a0 = _array_coupling(m.asm, sec, "A", pc.e31, pc.eps33S, 0.0, m.vec)
    b0 = _array_coupling(m.asm, sec, "B", pc.e31, pc.eps33S, 0.0, m.vec)
    a_sign = -1 if (m.vec @ a0[0]).real < 0 else 1
    ratio = (m.vec @ b0[1]) / (a_sign * (m.vec @ a0[0]))
    b_sign = -1 if ratio.real < 0 else 1
    for conn, sgn in (("A", a_sign), ("B", b_sign)):
        tc, ts, a, cp = out[conn]
        out[conn] = (sgn * tc, sgn * ts, a, cp)
    out["a_sign"] = a_sign
    out["b_sign"] = b_sign
    out["modes"] = m
    out["piezo"] = pc
    return out


def quasistatic_capacitance(preset: Preset, drive_voltage: float = 0.0, temperature: float = T_REF):
    """Low-frequency capacitance of arrays A and B: C_p + Θᵀ K⁻¹ Θ over all retained shape-function DOFs
    (both families), i.e. the clamped capacitance plus the motional contribution of the N-harmonic
    deformation the electrodes can excite. Other harmonics and axisymmetric in-plane strain are not in the
    basis, so this is a lower bound on the true free-deformation capacitance. Returns (C_A, C_B, info)."""
    em = stator_electromechanics(preset, drive_voltage, temperature, 0.0)
    m = em["modes"]
    K = stiffness_matrix(m.asm, _elastic_of(drive_voltage, temperature, 2 * math.pi * 40e3, 313.15))
    res = []
    info = {}
    for conn in ("A", "B"):
        tc, ts, area, cp = em[conn]
        mot = tc @ np.linalg.solve(K, tc) + ts @ np.linalg.solve(K, ts)
        res.append(cp + mot)
        info[conn] = {"clamped": cp, "motional": mot, "area": area}
    return res[0], res[1], info


def array_models(preset: Preset, damping: str = "measured") -> tuple:
    """The :class:`~.admittance.ArrayModel` of arrays A and B at the Table 3.4 conditions (20 °C, low field)
    with the stator's measured split and mode rotation and the given ``damping`` (:func:`build_motor`): the
    B0,N pair plus the static capacitance of everything else (quasi-static capacitance minus the pair's)."""
    stator = build_motor(preset, drive_voltage=admittance.LOW_FIELD, temperature=admittance.T_TABLE_3_4,
                         ideal=False, damping=damping).stator
    return _array_models(preset, stator.lam, stator.theta, stator.cp)


def _array_models(preset, lam, theta, cp):
    static = quasistatic_capacitance(preset, admittance.LOW_FIELD, admittance.T_TABLE_3_4)[:2]
    out = []
    for j in range(2):
        pair = float(np.sum(theta[:, j].real ** 2 / lam.real))
        out.append(admittance.ArrayModel(np.asarray(lam), np.asarray(theta[:, j]),
                                         complex(cp[j]) + static[j].real - cp[j].real - pair))
    return tuple(out)


def read_array(models) -> int:
    """Index of the array whose trace shows the higher mode's anti-resonance best (the larger k_eff read): the
    one Table 3.4 reports Q_m and k_eff on when the modes split."""
    return int(np.argmax([admittance.read(m).k_eff for m in models]))


_MODAL_Q: dict = {}


def modal_quality_factor(preset: Preset) -> float:
    """The modal Q of the stator's pair whose admittance, read as Table 3.4 was (:func:`admittance.read` on
    :func:`read_array`), gives the Q_m measured on its Table 3.4 row (``modal.admittance``). Reading a split,
    rotated pair by (3.2) gives less than its modal Q (mock Shinsei: 328 for a modal 418), so the modal value
    is found by inverting the reading; for a degenerate pair the two agree. Cached per stator."""
    key = (preset.stator_section, preset.stator_modal, preset.piezo_material, preset.n_waves, preset.n_w,
           preset.n_inplane)
    if key not in _MODAL_Q:
        target = measured_q_m(preset.stator_modal.admittance)
        s = build_motor(preset, drive_voltage=admittance.LOW_FIELD, temperature=admittance.T_TABLE_3_4, ideal=False,
                        damping="material").stator

        def read_q(q):
            models = _array_models(preset, s.lam.real * (1.0 + 1j / q), s.theta.real, s.cp)
            return admittance.read(models[read_array(models)]).q_m

        _MODAL_Q[key] = brentq(lambda q: read_q(q) - target, 0.3 * target, 10.0 * target, xtol=1e-3)
    return _MODAL_Q[key]


# --------------------------------------------------------------------------------------------------
# build_motor
# --------------------------------------------------------------------------------------------------
def _update(lam_rr: complex, f_targets: tuple[float, float]) -> np.ndarray:
    """(5.10) Λ_updated = Wᵀ Λ W with W = diag(f_c, f_s)/f_RR, f_RR = Re √λ / 2π."""
    f_rr = np.sqrt(lam_rr).real / (2 * math.pi)
    return np.array([lam_rr * (f / f_rr) ** 2 for f in f_targets], dtype=complex)


def _as_preset(preset, rotor) -> Preset:
    if isinstance(preset, Preset):
        return preset if rotor is None else preset.with_rotor(rotor)
    if isinstance(preset, str | Path):
        return load_preset(preset, rotor)
    raise TypeError(f"preset must be a name, a path or a Preset, got {type(preset).__name__}")


def build_motor(
    preset: str | Path | Preset,
    *,
    rotor: str | float | None = None,
    drive_voltage: float = 150.0,
    temperature: float = 303.15,
    ideal: bool = True,
    polymer_temperature: float | None = None,
    damping: str = "measured",
) -> Motor:
    """Build the linear motor model.

    Parameters
    ----------
    preset : packaged preset name ("usr60"), a YAML path, or a loaded ``Preset``.
    rotor : rotor key of the preset's array ("0.125", "nom", ...); default: the preset's selection.
    drive_voltage : drive amplitude [V peak]; selects the PZT properties (Table 5.1, interpolated).
    temperature : stator/rotor temperature [K]; scales f_ideal via each body's temp_coeff (hook) and the
        material hooks (flat by default).
    ideal : if True, Δf = 0 and Δθ = 0 (degenerate, aligned pair); if False the Table 5.4 split and the
        Table 3.5 mode rotation are applied.
    polymer_temperature : polymer temperature [K]; default ``temperature`` + the preset's offset (10 K: the
        thesis evaluated the polymer at 40 °C for a 30 °C motor, 5.2).
    damping : stator damping. "measured" (default): both modes get the modal loss factor that reproduces the
        Q_m measured on the stator's Table 3.4 row (:func:`modal_quality_factor`; modal data, like its
        frequencies, 5.10), which holds every loss of the mode's motion, and the coupling Θ̃ is the real part
        of the material one: the Q_p lag of d31 adds no modal damping (it rotates the admittance circle) and
        its power term, the cross term of the piezoceramic's loss form, has no sign of its own (negative above
        resonance, where the motors run). "material": the thesis's complex constants (2.7) alone, Θ̃ complex
        (2.4-3.4x the measured Q_m).
    """
    if damping not in ("measured", "material"):
        raise ValueError(f"damping must be 'measured' or 'material', got {damping!r}")
    p = _as_preset(preset, rotor)
    rs = p.rotor
    t_poly = (
        temperature + p.polymer_temperature_offset if polymer_temperature is None else polymer_temperature
    )
    f_drive_ref = p.stator_modal.f_ideal
    omega_ref = 2 * math.pi * f_drive_ref
    elastic = _elastic_of(drive_voltage, temperature, omega_ref, t_poly)

    # ---- stator -----------------------------------------------------------------------------------
    shift = 0.0 if ideal else p.stator_modal.mode_rotation
    em = stator_electromechanics(p, drive_voltage, temperature, shift)
    sm: _Modes = em["modes"]
    shares = {m: complex(sm.vec @ k @ sm.vec) for m, k in stiffness_by_material(sm.asm, elastic).items()}
    lam_rr_s = sum(shares.values())
    f_rr_s = float(np.sqrt(lam_rr_s).real / (2 * math.pi))
    ft_s = p.stator_modal.frequencies(temperature, ideal)
    theta = np.array([[sm.vec @ em[c][0] for c in ("A", "B")], [sm.vec @ em[c][1] for c in ("A", "B")]])
    lam_s = _update(lam_rr_s, ft_s)
    if damping == "measured":
        lam_s = lam_s.real * (1.0 + 1j / modal_quality_factor(p))
        theta = theta.real
    cp = np.array([em["A"][3], em["B"][3]], dtype=complex)
    if em["sensor"] is not None:
        th_sens = np.array([sm.vec @ em["sensor"][0], sm.vec @ em["sensor"][1]])
        th_sens = th_sens.real if damping == "measured" else th_sens
        c_sens = complex(em["sensor"][3])
        th_sens = _ro(th_sens)
    else:
        th_sens, c_sens = None, None
    stator = StatorModel(
        n_waves=p.n_waves,
        lam=_ro(lam_s),
        lam_rr=lam_rr_s,
        f_rr=f_rr_s,
        f_target=ft_s,
        contact_z=p.stator_section.contact_z,
        mode_index=sm.index,
        mode_frequencies=_ro(np.sqrt(np.abs(sm.omega2)) / (2 * math.pi)),
        _asm=sm.asm,
        _vec=sm.vec,
        theta=_ro(theta),
        cp=_ro(cp),
        theta_sensor=th_sens,
        c_sensor=c_sens,
        electrode_area=_ro(np.array([em["A"][2], em["B"][2]])),
        b_polarity_flipped=em["b_sign"] < 0,
        a_polarity_flipped=em["a_sign"] < 0,
        damping=damping,
        material_loss={m: v.imag / lam_rr_s.real for m, v in shares.items()},
    )

    # ---- rotor ------------------------------------------------------------------------------------
    rm = _modes(rs.section, p.n_waves, p.n_w, p.n_inplane, rs.modal.mode_index)
    Kr = stiffness_matrix(rm.asm, elastic)
    lam_rr_r = complex(rm.vec @ Kr @ rm.vec)
    ft_r = rs.modal.frequencies(temperature, ideal)
    rotor_model = BodyModel(
        n_waves=p.n_waves,
        lam=_ro(_update(lam_rr_r, ft_r)),
        lam_rr=lam_rr_r,
        f_rr=float(np.sqrt(lam_rr_r).real / (2 * math.pi)),
        f_target=ft_r,
        contact_z=rs.section.contact_z,
        mode_index=rm.index,
        mode_frequencies=_ro(np.sqrt(np.abs(rm.omega2)) / (2 * math.pi)),
        _asm=rm.asm,
        _vec=rm.vec,
    )

    # ---- contact, rigid body ------------------------------------------------------------------------
    poly = get_material(rs.polymer_material)
    E, G = poly.moduli(omega_ref, t_poly)
    contact = Contact(
        r_in=p.contact_r[0],
        r_out=p.contact_r[1],
        preload=p.preload,
        mu=rs.mu,
        thickness=p.polymer_thickness,
        E=E,
        G=G,
        nu=poly.nu,
        alpha=poly.alpha,
        omega_ref=omega_ref,
        polymer_temperature=t_poly,
        polymer=poly,
    )
    m_rot, j_rot = rs.section.mass_properties(_density)
    m_sta, j_sta = p.stator_section.mass_properties(_density)
    info = {
        "preset": p.name,
        "source": p.source,
        "stator_f_rr_hz": f_rr_s,
        "rotor_f_rr_hz": rotor_model.f_rr,
        "stator_f_rr_thesis_hz": p.stator_f_rr_thesis,
        "rotor_f_rr_thesis_hz": rs.f_rr_thesis,
        "rotor_f_fem_hz": rs.f_fem,
        "stator_mass_kg": m_sta,
        "stator_inertia_kgm2": j_sta,
        "rotor_body_mass_kg": m_rot,
        "rotor_body_inertia_kgm2": j_rot,
        "piezo": em["piezo"],
        "b_polarity_flipped": em["b_sign"] < 0,
    }
    return Motor(
        name=p.name,
        rotor_key=rs.key,
        n_waves=p.n_waves,
        two_sided=p.two_sided,
        stator=stator,
        rotor=rotor_model,
        contact=contact,
        rotor_inertia=j_sta if p.two_sided else j_rot,
        rotor_mass=m_rot,
        drive_voltage=drive_voltage,
        temperature=temperature,
        ideal=ideal,
        drive_band=p.drive_band,
        lowest_stable_hz=rs.lowest_stable_hz,
        info=info,
    )


def mode_shape_grid(body: BodyModel, n: int = 200) -> dict[str, np.ndarray]:
    """(r, W, U, V) of mode c on a radial grid over the body's Rayleigh-Ritz domain (for plots)."""
    r = np.linspace(body._asm.basis.a, body._asm.basis.b, n)
    W, U, V = body.shapes(r)
    return {"r": r, "W": W, "U": U, "V": V}


__all__ = [
    "BodyModel",
    "Contact",
    "IsotropicSolid",
    "Motor",
    "array_models",
    "modal_quality_factor",
    "read_array",
    "StatorModel",
    "build_motor",
    "mode_shape_grid",
    "quasistatic_capacitance",
    "sensor_voltage",
    "stator_electromechanics",
]
