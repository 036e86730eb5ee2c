"""Material models of the thesis, section 2.1 (complex constants, polymer interface, piezo constitutive law).

Conventions (DESIGN.md, (2.7)): complex constants carry the hysteretic loss,
``s = s'(1 − i/Q_m)``, ``d31 = d31'(1 − i/Q_p)``, ``ε^T = ε'(1 − i tan δ)``; metals
``s11 = (1/E')(1 − i/Q_m)``, ``s12 = −ν s11``; polymer ``E = E' + iE''``, ``G = G' + iG''``.
All values SI (Pa, m/V, F/m, kg/m³); temperatures in K.

Sources: Tables 5.1–5.3 via ``data/reference/materials.csv`` (PZT-4 by drive level at 30 °C, the two metals,
20 % Ekonol/PTFE at 40 °C/40 kHz); Table 3.6 for NEPEC N-61 (supplier data, lower confidence: the thesis
could not characterise it and used scaled PZT-4 values, 3.3.1); Table 3.9 for the 30 % Ekonol/PTFE blend of
the authentic Shinsei rotor (lower confidence); 3.3.3 for the polymer time-temperature shift factors.

Temperature hooks: every material has linear temperature coefficients about its reference temperature
(default 0, i.e. flat at the 30 °C / Table 5.x values); the thermal model may replace them
(``dataclasses.replace``). The polymer's temperature and frequency dependence is physical (3.3.3, below).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from functools import lru_cache

import numpy as np

from ..reference_data import reference_rows

EPS0 = 8.8541878128e-12  # vacuum permittivity [F/m]
T_REF = 303.15  # reference (controlled motor) temperature of Tables 5.1/5.2 [K]


# --------------------------------------------------------------------------------------------------
# plane-stress stiffness (2.11)
# --------------------------------------------------------------------------------------------------
def plane_stress_from_compliance(s11: complex, s12: complex) -> tuple[complex, complex]:
    """(c11, c12) of the plane-stress stiffness c = (s^E)^−1 of a transversely isotropic layer (2.11).

    c66 = (c11 − c12)/2 = 1/(2(s11 − s12)) follows from the isotropy of the plane.
    """
    den = s11 * s11 - s12 * s12
    return s11 / den, -s12 / den


def plane_stress_matrix(c11: complex, c12: complex) -> np.ndarray:
    """3×3 plane-stress matrix for (S1, S2, S6 = engineering shear)."""
    c66 = 0.5 * (c11 - c12)
    return np.array([[c11, c12, 0.0], [c12, c11, 0.0], [0.0, 0.0, c66]], dtype=complex)


@dataclass(frozen=True)
class ElasticConstants:
    """Plane-stress elastic constants of a layer at one operating point (complex, Pa) and density."""

    c11: complex
    c12: complex
    density: float


# --------------------------------------------------------------------------------------------------
# metals (Table 5.2)
# --------------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class IsotropicSolid:
    """Isotropic lossy solid (metals, Table 5.2; also used for the polymer layer inside the rotor's RR).

    Parameters
    ----------
    E : storage Young's modulus E' [Pa];  q_m : mechanical quality factor;  nu : Poisson's ratio;
    density : [kg/m³];  dE_dT : relative stiffness change per K about ``t_ref`` (hook, default 0);
    dinvq_dT : change of 1/Q_m per K (hook, default 0).
    """

    name: str
    E: float
    q_m: float
    nu: float
    density: float
    t_ref: float = T_REF
    dE_dT: float = 0.0
    dinvq_dT: float = 0.0

    def q_m_at(self, temperature: float = T_REF) -> float:
        return 1.0 / max(1.0 / self.q_m + self.dinvq_dT * (temperature - self.t_ref), 1e-9)

    def E_at(self, temperature: float = T_REF) -> float:
        return self.E * (1.0 + self.dE_dT * (temperature - self.t_ref))

    def elastic(self, temperature: float = T_REF) -> ElasticConstants:
        """Complex plane-stress constants via (2.7)/(2.11): s11 = (1/E')(1 − i/Q_m), s12 = −ν s11."""
        s11 = (1.0 / self.E_at(temperature)) * (1.0 - 1j / self.q_m_at(temperature))
        c11, c12 = plane_stress_from_compliance(s11, -self.nu * s11)
        return ElasticConstants(c11, c12, self.density)


# --------------------------------------------------------------------------------------------------
# piezoceramics (Table 5.1, Table 3.6) and (2.10)-(2.12)
# --------------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class PiezoConstants:
    """Piezo constants at one drive level and temperature, in the form (2.10) needs.

    c11, c12 : plane-stress c^E [Pa];  e31 : e = d c^E (2.12) [C/m²] (e32 = e31, e36 = 0);
    eps33S, eps33T : clamped and free permittivity [F/m], ε^S = ε^T − e dᵀ (2.12); d31 [m/V]; density.
    """

    c11: complex
    c12: complex
    e31: complex
    eps33S: complex
    eps33T: complex
    d31: complex
    density: float

    @property
    def elastic(self) -> ElasticConstants:
        return ElasticConstants(self.c11, self.c12, self.density)


@dataclass(frozen=True)
class Piezoceramic:
    """Piezoceramic whose permittivity, loss tangent, d31 and Q_p depend on drive level (Table 5.1).

    Drive-level dependence: linear interpolation in the drive voltage amplitude V_p between the table
    columns (100, 150, 175, 200 V_p, for the 0.5 mm rings). Below 100 V_p the 100–150 V_p segment is
    extrapolated linearly down to 0 V_p, which defines the *low-field limit* used for the Table 3.4
    capacitance check (ε'/ε0 = 1180, tan δ = 1.1 %, d31' = −106 pm/V, Q_p = 165 for PZT-4; the high-field
    data "asymptote at low field" to the low-field values, 3.3.1, and ε' is exactly linear in V_p in Table
    5.1). Above 200 V_p the 200 V_p values are held (clamped). s11^E and Q_m are field independent (3.3.1).

    Temperature hooks (default flat at the 30 °C values): ``deps_dT``, ``ds11_dT`` relative per K, and
    ``dtan_dT``, ``dinvqm_dT``, ``dinvqp_dT`` absolute per K, all about ``t_ref``.
    """

    name: str
    volts: tuple[float, ...]
    eps_rel: tuple[float, ...]
    tan_delta: tuple[float, ...]
    d31: tuple[float, ...]
    q_p: tuple[float, ...]
    s11E: float
    q_m: float
    nu: float
    density: float
    confidence: str = "thesis-measured"
    t_ref: float = T_REF
    deps_dT: float = 0.0
    ds11_dT: float = 0.0
    dtan_dT: float = 0.0
    dinvqm_dT: float = 0.0
    dinvqp_dT: float = 0.0

    def _interp(self, values: tuple[float, ...], v: float) -> float:
        x = np.asarray(self.volts, float)
        y = np.asarray(values, float)
        if v >= x[-1]:
            return float(y[-1])
        if v <= x[0]:
            slope = (y[1] - y[0]) / (x[1] - x[0])
            return float(y[0] + slope * (max(v, 0.0) - x[0]))
        return float(np.interp(v, x, y))

    def drive_table(self, drive_voltage: float) -> dict[str, float]:
        """Real drive-level parameters (ε'/ε0, tan δ, d31', Q_p) at ``drive_voltage`` [V peak]."""
        return {
            "eps_rel": self._interp(self.eps_rel, drive_voltage),
            "tan_delta": self._interp(self.tan_delta, drive_voltage),
            "d31": self._interp(self.d31, drive_voltage),
            "q_p": self._interp(self.q_p, drive_voltage),
        }

    def constants(self, drive_voltage: float = 150.0, temperature: float = T_REF) -> PiezoConstants:
        """Complex constants (2.7) and the derived c^E, e, ε^S of (2.10)–(2.12)."""
        p = self.drive_table(drive_voltage)
        dt = temperature - self.t_ref
        eps_t = (
            p["eps_rel"]
            * EPS0
            * (1.0 + self.deps_dT * dt)
            * (1.0 - 1j * (p["tan_delta"] + self.dtan_dT * dt))
        )
        inv_qp = 1.0 / p["q_p"] + self.dinvqp_dT * dt
        d31 = p["d31"] * (1.0 - 1j * inv_qp)
        inv_qm = 1.0 / self.q_m + self.dinvqm_dT * dt
        s11 = self.s11E * (1.0 + self.ds11_dT * dt) * (1.0 - 1j * inv_qm)
        s12 = -self.nu * s11
        c11, c12 = plane_stress_from_compliance(s11, s12)
        e31 = d31 * (c11 + c12)  # e = d c^E with d = [d31, d31, 0]
        eps_s = eps_t - 2.0 * e31 * d31  # ε^S = ε^T − e dᵀ
        return PiezoConstants(c11, c12, e31, eps_s, eps_t, d31, self.density)

    def elastic(self, temperature: float = T_REF) -> ElasticConstants:
        return self.constants(150.0, temperature).elastic


# --------------------------------------------------------------------------------------------------
# polymer interface (2.8) with the time-temperature superposition of 3.3.3
# --------------------------------------------------------------------------------------------------
#: shift factors of the 20 % Ekonol/PTFE shear data reduced to 40 °C (3.3.3): T [°C] -> log10 a_T
SHIFT_T_C = (25.0, 30.0, 32.5, 35.0, 40.0)
SHIFT_LOG_AT = (6.65, 3.75, 2.40, 0.90, 0.0)


def fit_wlf(t_c=SHIFT_T_C, log_at=SHIFT_LOG_AT, t0_c: float = 40.0) -> tuple[float, float]:
    """Least-squares WLF constants (C1, C2 [K]) of log a_T = −C1 (T − T0)/(C2 + T − T0)."""
    from scipy.optimize import least_squares

    dt = np.asarray(t_c) - t0_c
    y = np.asarray(log_at)

    def res(p):
        return -p[0] * dt / (p[1] + dt) - y

    sol = least_squares(res, x0=[10.0, 60.0], bounds=([0.1, 5.1 - dt.min()], [1e3, 1e4]))
    return float(sol.x[0]), float(sol.x[1])


@dataclass(frozen=True)
class ViscoelasticPolymer:
    """Ekonol/PTFE interface polymer: complex moduli vs. frequency and temperature; springs (2.8).

    Reference values ``E_ref = E' + iE''``, ``G_ref = G' + iG''`` at ``t_ref`` (40 °C) and ``f_ref`` (40 kHz),
    Table 5.3. Temperature enters through the measured shift factors a_T (3.3.3): piecewise linear in T
    between the measured temperatures 25–40 °C, and outside that range the WLF law fitted to those shifts
    (anchored to the end points so that log a_T is continuous). The modulus at (ω, T) is that of the reduced
    frequency ω a_T at 40 °C, times the vertical factor T/T0 (method of reduced variables, Ferry).

    Local frequency dependence: a constant loss tangent tan δ over a band implies, by Kramers–Kronig, a
    power law |M| ∝ ω^m with tan δ = tan(mπ/2), i.e. m = (2/π) arctan(tan δ) ≈ (2/π) tan δ (0.064 for E,
    0.081 for G). The thesis measured tan δ_G ≈ 0.13 flat over ten decades but G' rising only ~70 % over
    them, so this slope overstates the dependence far from 40 °C/40 kHz; it is a documented default that the
    thermal model may refine (``freq_exponent_E``/``_G`` override it when not None).
    """

    name: str
    E_storage: float
    E_loss: float
    G_storage: float
    G_loss: float
    density: float
    friction_coefficient: float
    nu: float
    t_ref: float = 313.15
    f_ref: float = 40e3
    confidence: str = "thesis-measured"
    freq_exponent_E: float | None = None
    freq_exponent_G: float | None = None
    wlf: tuple[float, float] = field(default=(0.0, 0.0))

    @property
    def E_ref(self) -> complex:
        return complex(self.E_storage, self.E_loss)

    @property
    def G_ref(self) -> complex:
        return complex(self.G_storage, self.G_loss)

    @property
    def alpha(self) -> float:
        """α = (1/(1 − 2ν))·((1 − ν)/(1 + ν)) of (2.8) (zero in-plane strain of the thin layer)."""
        nu = self.nu
        return (1.0 / (1.0 - 2.0 * nu)) * ((1.0 - nu) / (1.0 + nu))

    def log_shift(self, temperature: float) -> float:
        """log10 a_T relative to ``t_ref`` (positive below 40 °C: colder ≙ higher reduced frequency)."""
        t_c = temperature - 273.15
        lo, hi = SHIFT_T_C[0], SHIFT_T_C[-1]
        if lo <= t_c <= hi:
            return float(np.interp(t_c, SHIFT_T_C, SHIFT_LOG_AT))
        c1, c2 = self.wlf if self.wlf != (0.0, 0.0) else _wlf_constants()
        t0 = self.t_ref - 273.15

        def wlf(tc):
            return -c1 * (tc - t0) / (c2 + tc - t0)

        if t_c > hi:
            return float(wlf(t_c) - wlf(hi) + SHIFT_LOG_AT[-1])
        if c2 + t_c - t0 <= 0.5:  # below the WLF singularity (T∞): hold the value there
            t_c = t0 - c2 + 0.5
        return float(wlf(t_c) - wlf(lo) + SHIFT_LOG_AT[0])

    def _exponent(self, loss_tangent: float, override: float | None) -> float:
        return override if override is not None else (2.0 / math.pi) * math.atan(loss_tangent)

    def moduli(self, omega: float, temperature: float | None = None) -> tuple[complex, complex]:
        """Complex (E, G) [Pa] at angular frequency ``omega`` [rad/s] and polymer ``temperature`` [K]."""
        temperature = self.t_ref if temperature is None else temperature
        reduced = (omega / (2.0 * math.pi * self.f_ref)) * 10.0 ** self.log_shift(temperature)
        vertical = temperature / self.t_ref
        m_e = self._exponent(self.E_loss / self.E_storage, self.freq_exponent_E)
        m_g = self._exponent(self.G_loss / self.G_storage, self.freq_exponent_G)
        return self.E_ref * vertical * reduced**m_e, self.G_ref * vertical * reduced**m_g

    def springs(self, omega: float, thickness: float, temperature: float | None = None):
        """Distributed springs and dampers per unit area of (2.8).

        Returns
        -------
        k_n, c_n, k_t, c_t : float
            ``k_n = αE'/t`` [N/m³], ``c_n = αE''/(ωt)`` [N s/m³], ``k_t = G'/t``, ``c_t = G''/(ωt)``.
        """
        E, G = self.moduli(omega, temperature)
        a = self.alpha
        return (
            a * E.real / thickness,
            a * E.imag / (omega * thickness),
            G.real / thickness,
            G.imag / (omega * thickness),
        )

    def as_solid(self, omega: float | None = None, temperature: float | None = None) -> IsotropicSolid:
        """Equivalent lossy isotropic solid (E', Q = E'/E'') for the rotor's Rayleigh-Ritz matrices."""
        omega = 2.0 * math.pi * self.f_ref if omega is None else omega
        E, _ = self.moduli(omega, temperature)
        return IsotropicSolid(self.name, E.real, E.real / E.imag, self.nu, self.density)


@lru_cache(maxsize=1)
def _wlf_constants() -> tuple[float, float]:
    return fit_wlf()


# --------------------------------------------------------------------------------------------------
# the catalogue
# --------------------------------------------------------------------------------------------------
def _materials_csv() -> dict[str, dict[str, dict[str, str]]]:
    out: dict[str, dict[str, dict[str, str]]] = {}
    for row in reference_rows("materials.csv"):
        out.setdefault(row["material"], {})[row["property"]] = row
    return out


def _const(tab, mat, prop) -> float:
    return float(tab[mat][prop]["constant"])


def _by_volt(tab, mat, prop) -> tuple[float, ...]:
    return tuple(float(tab[mat][prop][k]) for k in ("v100", "v150", "v175", "v200"))


#: Table 3.6 supplier data, room temperature / low field: (NEPEC N-61, Staveley PZT-4)
TABLE_3_6 = {
    "eps_rel": (1400.0, 1300.0),
    "tan_delta": (0.003, 0.004),
    "d31": (-132e-12, -127e-12),
    "s11E": (13.1e-12, 12.8e-12),
    "q_m": (1800.0, 400.0),
    "nu": (0.31, 0.31),
    "density": (7790.0, 7500.0),
}

#: Table 3.9 manufacturer data for Ekonol/PTFE blends: (E [Pa], density [kg/m³])
TABLE_3_9 = {"20pct": (0.88e9, 1950.0), "30pct": (0.98e9, 1840.0)}


@lru_cache(maxsize=1)
def catalogue() -> dict[str, IsotropicSolid | Piezoceramic | ViscoelasticPolymer]:
    """All named materials. Keys are what presets use in ``material:`` fields."""
    tab = _materials_csv()
    volts = (100.0, 150.0, 175.0, 200.0)
    pzt4 = Piezoceramic(
        name="pzt4",
        volts=volts,
        eps_rel=_by_volt(tab, "pzt4", "eps33T_rel"),
        tan_delta=_by_volt(tab, "pzt4", "tan_delta"),
        d31=_by_volt(tab, "pzt4", "d31"),
        q_p=_by_volt(tab, "pzt4", "Q_p"),
        s11E=_const(tab, "pzt4", "s11E"),
        q_m=_const(tab, "pzt4", "Q_m"),
        nu=_const(tab, "pzt4", "poisson"),
        density=_const(tab, "pzt4", "density"),
    )
    # NEPEC N-61: "scaled PZT-4 measurements would have to suffice" (3.3.1). Each property is the PZT-4
    # value of Table 5.1 times the supplier ratio N-61/PZT-4 of Table 3.6 (Q_p: no supplier data, kept).
    r = {k: v[0] / v[1] for k, v in TABLE_3_6.items()}
    n61 = replace(
        pzt4,
        name="nepec_n61",
        eps_rel=tuple(x * r["eps_rel"] for x in pzt4.eps_rel),
        tan_delta=tuple(x * r["tan_delta"] for x in pzt4.tan_delta),
        d31=tuple(x * r["d31"] for x in pzt4.d31),
        s11E=pzt4.s11E * r["s11E"],
        q_m=pzt4.q_m * r["q_m"],
        density=TABLE_3_6["density"][0],
        confidence="lower: Table 3.6 supplier ratios applied to PZT-4 (N-61 not characterised, 3.3.1)",
    )
    bronze = IsotropicSolid(
        "phosphor_bronze_544",
        E=_const(tab, "phosphor_bronze_544", "E"),
        q_m=_const(tab, "phosphor_bronze_544", "Q_m"),
        nu=_const(tab, "phosphor_bronze_544", "poisson"),
        density=_const(tab, "phosphor_bronze_544", "density"),
    )
    alu = IsotropicSolid(
        "aluminium_6061",
        E=_const(tab, "aluminium_6061", "E"),
        q_m=_const(tab, "aluminium_6061", "Q_m"),
        nu=_const(tab, "aluminium_6061", "poisson"),
        density=_const(tab, "aluminium_6061", "density"),
    )
    p = "ekonol_ptfe_20pct_40C_40kHz"
    e_s, e_l = _const(tab, p, "E_storage"), _const(tab, p, "E_loss")
    g_s, g_l = _const(tab, p, "G_storage"), _const(tab, p, "G_loss")
    # Poisson's ratio from the isotropic relation at the same frequency/temperature: ν = E'/(2G') − 1 = 0.346
    nu_poly = e_s / (2.0 * g_s) - 1.0
    ek20 = ViscoelasticPolymer(
        "ekonol_ptfe_20pct",
        E_storage=e_s,
        E_loss=e_l,
        G_storage=g_s,
        G_loss=g_l,
        density=_const(tab, p, "density"),
        friction_coefficient=_const(tab, p, "friction_coefficient"),
        nu=nu_poly,
    )
    # 30 % blend (authentic Shinsei rotor, Sumikasuper S300 presumed, 3.1.1/3.3.3): not characterised.
    # Moduli = 20 % values scaled by the Table 3.9 nominal-modulus ratio 0.98/0.88 (same loss tangents),
    # density from Table 3.9, μ = 0.152 measured in situ (3.3.3). Lower confidence.
    s = TABLE_3_9["30pct"][0] / TABLE_3_9["20pct"][0]
    ek30 = replace(
        ek20,
        name="ekonol_ptfe_30pct",
        E_storage=e_s * s,
        E_loss=e_l * s,
        G_storage=g_s * s,
        G_loss=g_l * s,
        density=TABLE_3_9["30pct"][1],
        friction_coefficient=0.152,
        confidence="lower: 20 % blend data scaled by the Table 3.9 modulus ratio; μ measured (3.3.3)",
    )
    return {m.name: m for m in (pzt4, n61, bronze, alu, ek20, ek30)}


def get_material(name: str):
    """Look a material up by name (raises KeyError listing the known names)."""
    cat = catalogue()
    if name not in cat:
        raise KeyError(f"unknown material {name!r}; known: {', '.join(sorted(cat))}")
    return cat[name]
