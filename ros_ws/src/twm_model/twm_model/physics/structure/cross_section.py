"""Radially piecewise laminated cross-sections, teeth and electrode patterns (thesis 2.2.1, 3.1, 5.1.1).

A body (stator or rotor) is a set of radial segments; each segment holds layers ``(material, z_bottom,
z_top)`` in the body's own z coordinate (z = 0 is the Kirchhoff reference plane, z points from the stator
toward the rotor, DESIGN.md). Segments inward of the Rayleigh-Ritz domain (the stator hub inside the clamp
radius) are rigid: they count for mass, inertia and plots only.

Teeth are mass only (rigid-body motion following the Kirchhoff kinematics of their section, zero strain
energy, 5.3.1), with the slits between the teeth removed through a radius-dependent fill fraction
``1 − n_teeth·slit_width/(2πr)``. Their radial-axial section is a trapezoid (USR60: sloped inner flank) or a
rectangle (symmetric prototype), teeth may point up (z_tip > z_base) or down.

Electrodes: the potential pattern (2.27) is ±1 on poled sectors and 0 elsewhere; every sector is inset by
half the etch-line width (3.1.6, ≈ 1 mm) at each end, an arc that depends on radius (g/(2r)). The
circumferential integrals ∫cos Nθ, ∫sin Nθ over the sectors are evaluated analytically (the thesis used
Simpson's rule), per radial quadrature point.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Layer:
    """One homogeneous layer of a radial segment, z in [z_bottom, z_top] [m]."""

    material: str
    z_bottom: float
    z_top: float
    piezo_ring: str | None = None  # name of the piezo ring (electroded layer) this layer is

    @property
    def thickness(self) -> float:
        return self.z_top - self.z_bottom


@dataclass(frozen=True)
class Segment:
    """A radial segment r in [r_in, r_out] [m] with its stack of layers."""

    name: str
    r_in: float
    r_out: float
    layers: tuple[Layer, ...]


@dataclass(frozen=True)
class Teeth:
    """Circumferentially slit teeth (mass only). Trapezoidal section: base at ``z_base``, tip at ``z_tip``.

    At height z the tooth spans radially from ``r_base_in + (r_tip_in − r_base_in)·s`` to
    ``r_base_out + (r_tip_out − r_base_out)·s`` with s = (z − z_base)/(z_tip − z_base).
    """

    count: int
    material: str
    z_base: float
    z_tip: float
    r_base_in: float
    r_base_out: float
    r_tip_in: float
    r_tip_out: float
    slit_width: float

    def fill(self, r: np.ndarray) -> np.ndarray:
        """Circumferential fill fraction at radius r (1 − slits)."""
        r = np.asarray(r, float)
        return np.clip(1.0 - self.count * self.slit_width / (2.0 * np.pi * r), 0.0, 1.0)

    def z_interval(self, r: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(z_lo, z_hi) of tooth material at radius r (z_lo = z_hi where there is none)."""
        r = np.asarray(r, float)
        h = self.z_tip - self.z_base
        # s-range where r_in(s) <= r <= r_out(s), s in [0, 1]; both bounds linear in s
        lo, hi = np.zeros_like(r), np.ones_like(r)
        for r0, r1, inner in (
            (self.r_base_in, self.r_tip_in, True),
            (self.r_base_out, self.r_tip_out, False),
        ):
            dr = r1 - r0
            if abs(dr) < 1e-15:
                ok = (r >= r0) if inner else (r <= r0)
                hi = np.where(ok, hi, -1.0)
                continue
            s_star = (r - r0) / dr
            # inner bound: need r >= r0 + dr s ; outer bound: need r <= r0 + dr s
            if (inner and dr > 0) or (not inner and dr < 0):
                hi = np.minimum(hi, s_star)
            else:
                lo = np.maximum(lo, s_star)
        hi = np.maximum(hi, lo)
        z_a = self.z_base + h * lo
        z_b = self.z_base + h * hi
        return np.minimum(z_a, z_b), np.maximum(z_a, z_b)

    @property
    def r_min(self) -> float:
        return min(self.r_base_in, self.r_tip_in)

    @property
    def r_max(self) -> float:
        return max(self.r_base_out, self.r_tip_out)

    @property
    def breakpoints(self) -> tuple[float, ...]:
        return tuple(sorted({self.r_base_in, self.r_base_out, self.r_tip_in, self.r_tip_out}))

    @property
    def tip_range(self) -> tuple[float, float]:
        return (self.r_tip_in, self.r_tip_out)


@dataclass(frozen=True)
class PiezoRing:
    """An electroded piezo layer. ``poling`` = +1 if poled along +z; ``electrode_face`` = free (patterned)
    face, the bonded face being grounded to the substrate (2.27)."""

    name: str
    poling: int
    electrode_face: str

    @property
    def field_sign(self) -> int:
        """f in E3 = −f·v·φ/t_p (E3 along the poling axis; f = +1 reproduces the thesis's (2.28))."""
        return self.poling if self.electrode_face == "top" else -self.poling


@dataclass(frozen=True)
class Sector:
    """One electrode sector [theta_start, theta_end] [rad] on ``ring`` with potential sign ``polarity``,
    connected to array ``connection`` ('A', 'B', 'sensor' or 'none')."""

    ring: str
    theta_start: float
    theta_end: float
    polarity: int
    connection: str


@dataclass(frozen=True)
class ElectrodeLayout:
    sectors: tuple[Sector, ...]
    etch_width: float
    kind: str

    def of(self, connection: str) -> tuple[Sector, ...]:
        return tuple(s for s in self.sectors if s.connection == connection)

    @property
    def has_sensor(self) -> bool:
        return any(s.connection == "sensor" for s in self.sectors)


def shinsei_layout(
    n_waves: int, ring: str, sectors_per_array: int = 8, etch_width: float = 1e-3
) -> ElectrodeLayout:
    """USR60 / mock Shinsei pattern (3.1.1): arrays A and B of ``sectors_per_array`` half-wave sectors
    (π/N) of alternating polarity, B offset from A by λ/4 modulo λ; the remaining wavelength is four
    quarter-wave slivers: the one between A and B is the sensor, three are unused.

    A's sector k is centred at kπ/N (so A couples to mode c = cos Nθ only), the sensor spans
    [nπ/N − π/(2N), nπ/N], B's sectors are centred at nπ/N + π/(2N) + kπ/N (couples to mode s only).
    B's polarity is (−1)^k here; ``motor`` orients it so that V_B = i V_A drives the backward wave (positive speed).
    """
    n = n_waves
    half = math.pi / n
    q = half / 2.0
    m = sectors_per_array
    if 2 * m * half + 4 * q > 2 * math.pi + 1e-12:
        raise ValueError("too many sectors for one circumference")
    sectors = []
    for k in range(m):
        c = k * half
        sectors.append(Sector(ring, c - q, c + q, (-1) ** k, "A"))
    a_end = (m - 1) * half + q
    sectors.append(Sector(ring, a_end, a_end + q, 1, "sensor"))
    b0 = a_end + q
    for k in range(m):
        sectors.append(Sector(ring, b0 + k * half, b0 + (k + 1) * half, (-1) ** k, "B"))
    start = b0 + m * half
    while start + q <= 2 * math.pi - q + 1e-9:
        sectors.append(Sector(ring, start, start + q, 1, "none"))
        start += q
    return ElectrodeLayout(tuple(sectors), etch_width, "shinsei")


def bimorph_layout(
    n_waves: int,
    lower: str,
    upper: str,
    sensor_sector: int | None = None,
    disconnected_sector: int | None = None,
    etch_width: float = 1e-3,
) -> ElectrodeLayout:
    """Symmetric prototype pattern (3.1.3/3.1.4): each ring a full array of 2N half-wave sectors of
    alternating polarity; the lower ring is array A (sectors centred at kπ/N), the upper ring array B,
    offset by half a sector (λ/4). One-sided motor: lower sector ``sensor_sector`` is the sensor and upper
    sector ``disconnected_sector`` is left unconnected (17 active per side); two-sided: all 18 active.
    """
    n = n_waves
    half = math.pi / n
    q = half / 2.0
    sectors = []
    for k in range(2 * n):
        c = k * half
        conn = "sensor" if k == sensor_sector else "A"
        sectors.append(Sector(lower, c - q, c + q, (-1) ** k, conn))
    for k in range(2 * n):
        c = k * half + q
        conn = "none" if k == disconnected_sector else "B"
        sectors.append(Sector(upper, c - q, c + q, (-1) ** k, conn))
    return ElectrodeLayout(tuple(sectors), etch_width, "bimorph")


def sector_integrals(
    sectors: tuple[Sector, ...], n_waves: int, r: np.ndarray, etch_width: float, shift: float = 0.0
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Analytic circumferential integrals of a pattern at radii r.

    Returns (∫φ cos Nθ dθ, ∫φ sin Nθ dθ, ∫|φ| dθ) each of shape r.shape, with every sector inset by
    etch_width/(2r) at both ends and rotated by ``shift`` [rad] (mode rotation Δθ, 5.1.1).
    """
    r = np.asarray(r, float)
    n = n_waves
    ic = np.zeros_like(r)
    is_ = np.zeros_like(r)
    length = np.zeros_like(r)
    inset = 0.5 * etch_width / r
    for s in sectors:
        t1 = s.theta_start + shift + inset
        t2 = s.theta_end + shift - inset
        ok = t2 > t1
        t2 = np.where(ok, t2, t1)
        ic += s.polarity * (np.sin(n * t2) - np.sin(n * t1)) / n
        is_ += s.polarity * (np.cos(n * t1) - np.cos(n * t2)) / n
        length += t2 - t1
    return ic, is_, length


@dataclass(frozen=True)
class CrossSection:
    """A body's geometry.

    Attributes
    ----------
    segments : radial segments (sorted, non-overlapping);  teeth : tooth rings (mass only);
    rr_inner : inner radius of the Rayleigh-Ritz domain [m] (clamp radius of the stator, inner radius of the
    rotor); boundary : "clamped-free" or "free-free";  contact_z : z of the contact surface [m] (tooth tips of
    the stator; the polymer face of the rotor, < 0);  contact_r : radial extent of that surface [m];
    piezo_rings, electrodes : the stator's actuators (empty/None for rotors).
    """

    segments: tuple[Segment, ...]
    teeth: tuple[Teeth, ...]
    rr_inner: float
    boundary: str
    contact_z: float
    contact_r: tuple[float, float]
    piezo_rings: tuple[PiezoRing, ...] = ()
    electrodes: ElectrodeLayout | None = None

    @property
    def rr_outer(self) -> float:
        return max(max(s.r_out for s in self.segments), max((t.r_max for t in self.teeth), default=0.0))

    @property
    def r_min(self) -> float:
        return min(s.r_in for s in self.segments)

    def breakpoints(self) -> np.ndarray:
        pts = {self.rr_inner, self.rr_outer}
        for s in self.segments:
            pts.update((s.r_in, s.r_out))
        for t in self.teeth:
            pts.update(t.breakpoints)
        pts = np.array(sorted(p for p in pts if self.rr_inner - 1e-15 <= p <= self.rr_outer + 1e-15))
        return pts

    def ring(self, name: str) -> PiezoRing:
        for p in self.piezo_rings:
            if p.name == name:
                return p
        raise KeyError(name)

    def layers_at(self, r: float) -> tuple[Layer, ...]:
        for s in self.segments:
            if s.r_in <= r < s.r_out or (r == s.r_out and s is self.segments[-1]):
                return s.layers
        return ()

    # -- rigid-body properties ----------------------------------------------------------------------
    def mass_properties(self, density_of, r_from: float | None = None) -> tuple[float, float]:
        """(mass [kg], polar moment of inertia about the axis [kg m²]) of the whole body (incl. hub, teeth).

        ``density_of(material) -> kg/m³``. Exact for the layers; teeth by 400-point Gauss quadrature.
        """
        m = 0.0
        j = 0.0
        for s in self.segments:
            if r_from is not None and s.r_out <= r_from:
                continue
            a = s.r_in if r_from is None else max(s.r_in, r_from)
            for lay in s.layers:
                rho = density_of(lay.material)
                m += rho * lay.thickness * math.pi * (s.r_out**2 - a**2)
                j += rho * lay.thickness * math.pi * (s.r_out**4 - a**4) / 2.0
        for t in self.teeth:
            x, w = np.polynomial.legendre.leggauss(400)
            a, b = t.r_min, t.r_max
            r = 0.5 * (b - a) * x + 0.5 * (b + a)
            w = 0.5 * (b - a) * w
            zl, zh = t.z_interval(r)
            area = (zh - zl) * t.fill(r) * 2.0 * np.pi * r
            rho = density_of(t.material)
            m += rho * float(np.sum(w * area))
            j += rho * float(np.sum(w * area * r**2))
        return m, j
