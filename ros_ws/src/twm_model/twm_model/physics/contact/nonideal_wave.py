"""Contact response to a general (non-ideal) wave: multi-harmonic AFT over a wavelength (thesis 2.2.5, 5.1.3).

When the drive phases are not in quadrature, their amplitudes differ, the stator modes are split (5.10) or
rotated against the electrodes, the wave has a standing part and every point of a contact circle follows
its own trajectory. The modal states are then truncated Fourier series of odd harmonics (only odd ones
appear, 5.1.3) and the contact is marched at ``n_theta`` points per wavelength (the thesis used 50) on each
of the radial points; by circumferential periodicity and the half-wave symmetry of odd harmonics, half a
wavelength represents the whole annulus.

Unknowns (real, ``8 len(orders) + 2``): for each harmonic order n, the real and imaginary parts of the
stator pair (Z_c, Z_s) and the rotor pair, then h_r [m] and Ω [rad/s]:
``[Re Z_sc, Im Z_sc, Re Z_ss, Im Z_ss, Re Z_rc, Im Z_rc, Re Z_rs, Im Z_rs]`` per order.
"""

from dataclasses import dataclass

import numpy as np

from .interface import Kinematics, march, periodic_derivative

TWO_PI = 2.0 * np.pi
PER_ORDER = 8


@dataclass(frozen=True)
class WaveGrid:
    """Discretisation of the non-ideal contact.

    Attributes
    ----------
    orders : tuple of int
        Odd harmonic orders kept (default 1, 3, 5 as the thesis).
    n_theta : int
        Circumferential points per wavelength (thesis: 50).
    n_steps : int
        Time steps per period (thesis: 250).
    """

    orders: tuple = (1, 3, 5)
    n_theta: int = 50
    n_steps: int = 250

    def __post_init__(self):
        if not self.orders or any(n < 1 or n % 2 == 0 for n in self.orders):
            raise ValueError(f"harmonic orders must be odd and >= 1, got {self.orders}")
        if len(set(self.orders)) != len(self.orders) or self.orders[0] != 1:
            raise ValueError(f"harmonic orders must be distinct and start with 1, got {self.orders}")
        if self.n_theta < 4 or self.n_theta % 2 or self.n_steps < 8:
            raise ValueError("an even n_theta >= 4 and n_steps >= 8 are needed")

    @property
    def n_dof(self):
        """Number of real unknowns, 8 N_h + 2 (5.1.3)."""
        return PER_ORDER * len(self.orders) + 2


@dataclass(frozen=True)
class Points:
    """Contact points over one wavelength: radius index, cos Nθ, sin Nθ and area weight [m^2]."""

    radius: np.ndarray
    cos: np.ndarray
    sin: np.ndarray
    area: np.ndarray


def points(surface, grid):
    """The (r_j, θ_l) contact points of half a wavelength with their share of the whole annulus's area.

    With odd orders only, a point half a wavelength on (Nθ + π) follows the same trajectory half a period
    later: its modal shapes and its odd Fourier coefficients both change sign, its DC terms and losses do
    not, so the second half-wavelength contributes exactly what the first does.
    """
    n_r = surface.r.size
    half = grid.n_theta // 2
    ntheta = np.arange(half) * TWO_PI / grid.n_theta  # Nθ_l over half a wavelength
    radius = np.repeat(np.arange(n_r), half)
    angle = np.tile(ntheta, n_r)
    area = np.repeat(surface.area_weight, half) / half
    return Points(radius, np.cos(angle), np.sin(angle), area)


def kinematics(surface, omega, grid):
    """Kinematics of every contact point for the multi-harmonic unknowns (see module docstring).

    With z(t) = Re Σ_n Z⁽ⁿ⁾ e^{inφ}, φ = ωt, a mode pair gives w = W (z_c cos Nθ + z_s sin Nθ) and
    v = Vt (z_c sin Nθ - z_s cos Nθ) (DESIGN.md); Δw = w_s - w_r - h_r and δ = v_s - v_r - Ω r t.
    """
    pts = points(surface, grid)
    n_steps, orders = grid.n_steps, grid.orders
    n_total = 2 * n_steps
    dt = TWO_PI / (omega * n_steps)
    phase = -np.pi + TWO_PI * np.arange(n_total) / n_steps
    fns = [np.ones(n_total), dt * np.arange(n_total)]
    for n in orders:
        fns += [np.cos(n * phase), np.sin(n * phase)]
    one, time = 0, 1
    n_dof = grid.n_dof
    fn = np.zeros((3, n_dof), dtype=np.int64)
    coef = np.zeros((3, pts.radius.size, n_dof))
    c, s = pts.cos, pts.sin
    bodies = ((surface.w_s[pts.radius], surface.vt_s[pts.radius], 1.0),
              (surface.w_r[pts.radius], surface.vt_r[pts.radius], -1.0))
    for h, n in enumerate(orders):
        cos_n, sin_n = 2 + 2 * h, 3 + 2 * h
        base = PER_ORDER * h
        for b, (w, vt, sign) in enumerate(bodies):
            # unknowns of this body and order: Re Z_c, Im Z_c, Re Z_s, Im Z_s
            idx = base + 4 * b + np.arange(4)
            w_shape = sign * np.array([w * c, w * c, w * s, w * s])
            v_shape = sign * np.array([vt * s, vt * s, -vt * c, -vt * c])
            # Re(Z e^{inφ}) = X cos nφ - Y sin nφ; d/dt = -nω (X sin nφ + Y cos nφ)
            fn[0, idx] = fn[2, idx] = [cos_n, sin_n, cos_n, sin_n]
            fn[1, idx] = [sin_n, cos_n, sin_n, cos_n]
            coef[0, :, idx] = w_shape * np.array([1, -1, 1, -1])[:, None]
            coef[2, :, idx] = v_shape * np.array([1, -1, 1, -1])[:, None]
            coef[1, :, idx] = -n * omega * w_shape
    height, speed = n_dof - 2, n_dof - 1
    r = surface.r[pts.radius]
    fn[:, height] = one
    coef[0, :, height] = -1.0
    fn[0, speed], fn[1, speed], fn[2, speed] = one, one, time
    coef[2, :, speed] = -r
    last = phase[n_steps:]
    projection = np.vstack([np.ones(n_steps)] + [np.exp(-1j * n * last) for n in orders]) / n_steps
    return Kinematics(np.vstack(fns), fn, coef, projection, dt), pts


@dataclass(frozen=True)
class WaveResponse:
    """Multi-harmonic contact forces and losses.

    Attributes
    ----------
    stator_force, rotor_force : ndarray, shape (n_orders, 2), complex
        Modal contact force coefficients F⁽ⁿ⁾ of modes (c, s) [N kg^-½] (2.38; stator doubled when
        two-sided, 5.11).
    axial_force, torque : float
        DC axial force per face [N] and interface torque [N m] (2.66, 5.12).
    d_stator_force, d_rotor_force : ndarray, shape (n_orders, 2, n_dof), complex, or None
    d_axial_force, d_torque : ndarray, shape (n_dof,), or None
    loss_normal, loss_shear, loss_friction : float
        (5.34)-(5.36), all faces [W].
    contact_fraction, stick_fraction : float
    """

    stator_force: np.ndarray
    rotor_force: np.ndarray
    axial_force: float
    torque: float
    d_stator_force: np.ndarray
    d_rotor_force: np.ndarray
    d_axial_force: np.ndarray
    d_torque: np.ndarray
    loss_normal: float
    loss_shear: float
    loss_friction: float
    contact_fraction: float
    stick_fraction: float


def evaluate(x, kin, pts, surface, interface, omega, jacobian=True):
    """Contact response of the multi-harmonic state ``x`` (the time-domain step of the AFT, 2.2.7).

    Fourier coefficients of the real force signals are 2× the projections for n ≥ 1 (2.62). ``jacobian``
    is passed to :func:`~.contact.march` (True, False or the unknowns to differentiate).
    """
    resp = march(kin, x, interface, jacobian)
    faces = surface.faces
    w_s, vt_s = surface.w_s[pts.radius], surface.vt_s[pts.radius]
    w_r, vt_r = surface.w_r[pts.radius], surface.vt_r[pts.radius]
    a = pts.area
    # (n_points, 2 modes) weights of f_w and f_v in each body's modal force
    stator_w = -faces * np.stack([a * w_s * pts.cos, a * w_s * pts.sin], axis=1)
    stator_v = -faces * np.stack([a * vt_s * pts.sin, -a * vt_s * pts.cos], axis=1)
    rotor_w = np.stack([a * w_r * pts.cos, a * w_r * pts.sin], axis=1)
    rotor_v = np.stack([a * vt_r * pts.sin, -a * vt_r * pts.cos], axis=1)
    g_w, g_v = 2.0 * resp.g_w[:, 1:], 2.0 * resp.g_v[:, 1:]
    stator = g_w.T @ stator_w + g_v.T @ stator_v
    rotor = g_w.T @ rotor_w + g_v.T @ rotor_v
    r = surface.r[pts.radius]
    d_stator = d_rotor = d_axial = d_torque = None
    if resp.dg_w is not None:
        dg_w, dg_v = 2.0 * resp.dg_w[:, 1:], 2.0 * resp.dg_v[:, 1:]
        d_stator = np.einsum("jhm,jb->hbm", dg_w, stator_w) + np.einsum("jhm,jb->hbm", dg_v, stator_v)
        d_rotor = np.einsum("jhm,jb->hbm", dg_w, rotor_w) + np.einsum("jhm,jb->hbm", dg_v, rotor_v)
        d_axial = a @ resp.dg_w[:, 0].real
        d_torque = faces * (a * r) @ resp.dg_v[:, 0].real
    shear = periodic_derivative(resp.v_c, omega)
    loss_shear = faces * a @ np.mean(shear * resp.f_v, axis=1)
    contact_area = a @ resp.contact
    return WaveResponse(
        stator_force=stator, rotor_force=rotor, axial_force=float(a @ resp.g_w[:, 0].real),
        torque=float(faces * (a * r) @ resp.g_v[:, 0].real), d_stator_force=d_stator, d_rotor_force=d_rotor,
        d_axial_force=d_axial, d_torque=d_torque, loss_normal=float(faces * a @ resp.normal_power),
        loss_shear=float(loss_shear), loss_friction=float(faces * a @ resp.friction_power),
        contact_fraction=float(contact_area / a.sum()),
        stick_fraction=float(a @ resp.stick / contact_area) if contact_area > 0 else 0.0,
    )
