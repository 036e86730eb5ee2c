"""Contact response to an ideal traveling wave: one trajectory per radius (thesis 5.1.3, 5.4).

For a pure forward wave w_s = Re(A e^{i(ωt - Nθ)}) W_s(r) every point of a contact circle follows the same
trajectory, phase-shifted by Nθ, so the contact problem is marched once per radius at θ = 0 and the
circumferential integrals (2.38), (2.41) reduce to the first and zeroth Fourier coefficients of that
trajectory (the argument of (5.13)-(5.16)). Phases are referred to the stator wave: the stator's forward
amplitude A is real and positive, so the time grid starts at a trough (t = -T/2), where contact is least.

Solver unknowns carried through the march (``N_DOF = 5``): A [m kg^½], the rotor's forward amplitude
a_r = p + iq [m kg^½], the rotor height h_r [m] and speed Ω [rad/s].
"""

from dataclasses import dataclass
from functools import cached_property

import numpy as np

from .interface import Kinematics, march, periodic_derivative, simpson_weights

N_DOF = 5
TWO_PI = 2.0 * np.pi


@dataclass(frozen=True)
class ContactSurface:
    """Radial sampling of the contact annulus and the modal shapes on it.

    Attributes
    ----------
    r : ndarray, shape (n_r,)
        Radii of the contact points [m].
    weight : ndarray, shape (n_r,)
        Quadrature weights for ∫ g(r) dr over the annulus [m] (Simpson's rule, 5.1.3).
    w_s, vt_s : ndarray
        Stator mode-c shapes at the tooth tips: normal W and tangential Vt amplitude [kg^-½].
    w_r, vt_r : ndarray
        Rotor mode-c shapes at the polymer face [kg^-½].
    faces : int
        1, or 2 for two-sided operation (5.11)/(5.12).
    """

    r: np.ndarray
    weight: np.ndarray
    w_s: np.ndarray
    vt_s: np.ndarray
    w_r: np.ndarray
    vt_r: np.ndarray
    faces: int = 1

    @classmethod
    def annulus(cls, r_in, r_out, stator_surface, rotor_surface, faces=1, n_radial=7):
        """Sample ``n_radial`` equally spaced radii (the thesis used seven) on [r_in, r_out].

        ``stator_surface`` and ``rotor_surface`` map radii to (W, Vt).
        """
        r = np.linspace(r_in, r_out, n_radial)
        w_s, vt_s = stator_surface(r)
        w_r, vt_r = rotor_surface(r)
        return cls(r, simpson_weights(n_radial) * (r_out - r_in), np.asarray(w_s, float),
                   np.asarray(vt_s, float), np.asarray(w_r, float), np.asarray(vt_r, float), faces)

    @cached_property
    def area_weight(self):
        """Weights of ∫∫ g r dr dθ for a θ-independent g [m^2]."""
        return TWO_PI * self.weight * self.r

    @cached_property
    def mean_radius(self):
        """Area-weighted mean contact radius [m]."""
        return float(np.sum(self.area_weight * self.r) / np.sum(self.area_weight))


@dataclass(frozen=True)
class ContactResponse:
    """Contact forces, their derivatives and the contact losses for one state.

    Complex modal forces are forward-wave amplitudes of mode c (mode s carries -i times them).
    Derivative arrays have one entry per unknown (A, p, q, h_r, Ω).

    Attributes
    ----------
    stator_force, rotor_force : complex
        Modal contact forces on stator (2.38, doubled when two-sided, 5.11) and rotor [N kg^-½].
    axial_force : float
        Time-averaged axial interface force <f_int> on one rotor [N] (2.41, 2.66).
    torque : float
        Time-averaged interface torque on the rotor(s) <τ_int> [N m] (2.41, 5.12).
    d_stator_force, d_rotor_force, d_axial_force, d_torque : ndarray
        Derivatives with respect to the unknowns.
    loss_normal, loss_shear, loss_friction : float
        Polymer normal and shear deformation and friction losses [W] (5.34)-(5.36), all faces.
    contact_fraction : float
        Area- and time-fraction of the annulus in contact [-].
    stick_fraction : float
        Fraction of the in-contact area-time that sticks [-].
    profiles : dict or None
        Last-period trajectories per radius (see :func:`evaluate`).
    """

    stator_force: complex
    rotor_force: complex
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
    profiles: dict = None


def kinematics(surface, omega, n_steps=250):
    """Kinematics of the θ = 0 contact points for the unknowns (A, p, q, h_r, Ω), two periods.

    With w = Re(a e^{iωt}) W and v = Re(i a e^{iωt}) Vt at θ = 0 (DESIGN.md), φ = ωt and a_r = p + iq:
    Δw = W_s A cos φ - W_r (p cos φ - q sin φ) - h_r and δ = -Vt_s A sin φ + Vt_r (p sin φ + q cos φ) - Ω r t.
    The grid starts at a trough of the stator wave (φ = -π).

    Parameters
    ----------
    surface : ContactSurface
    omega : float
        Drive angular frequency [rad/s].
    n_steps : int
        Time steps per period (the thesis used 250).

    Returns
    -------
    contact.Kinematics
    """
    n_total = 2 * n_steps
    dt = TWO_PI / (omega * n_steps)
    phase = -np.pi + TWO_PI * np.arange(n_total) / n_steps
    time_fn = np.vstack([np.cos(phase), np.sin(phase), np.ones(n_total), dt * np.arange(n_total)])
    cos, sin, one, time = range(4)
    ws, wr, vs, vr = surface.w_s, surface.w_r, surface.vt_s, surface.vt_r
    zero = np.zeros_like(ws)
    # Unknowns:          A                p               q               h_r        Ω
    fn = np.array([[cos, cos, sin, one, one],      # Δw
                   [sin, sin, cos, one, one],      # Δẇ
                   [sin, sin, cos, one, time]])    # δ
    coef = np.array([
        [ws, -wr, wr, zero - 1.0, zero],
        [-omega * ws, omega * wr, omega * wr, zero, zero],
        [-vs, vr, vr, zero, -surface.r],
    ]).transpose(0, 2, 1)
    last = phase[n_steps:]
    projection = np.vstack([np.ones(n_steps), np.exp(-1j * last)]) / n_steps
    return Kinematics(time_fn, fn, np.ascontiguousarray(coef), projection, dt)


def evaluate(x, kin, surface, interface, omega, profiles=False):
    """Contact response for the ideal-wave state ``x`` (the time-domain step of the AFT, 2.2.7).

    Parameters
    ----------
    x : array_like, shape (5,)
        (A, p, q, h_r, Ω): stator and rotor forward amplitudes [m kg^½], rotor height [m], speed [rad/s].
    kin : contact.Kinematics
        From :func:`kinematics` for this surface and drive frequency.
    surface : ContactSurface
    interface : contact.Interface
        Polymer springs and dampers at this drive frequency (2.8).
    omega : float
        Drive angular frequency [rad/s].
    profiles : bool
        Also return last-period trajectories per radius (as Figure 5.5): phase ωt [rad], stator w_s and
        rotor w_r + h_r [m], normal pressure f_w, friction limit f_max and traction f_v [Pa], shear v_c [m],
        stick flags; each of shape (n_r, n_steps).

    Returns
    -------
    ContactResponse
    """
    x = np.asarray(x, float)
    pts = march(kin, x, interface)
    area = surface.area_weight
    faces = surface.faces
    (fw0, fw1), (fv0, fv1) = pts.g_w.T, pts.g_v.T
    d_fw0, d_fw1 = pts.dg_w[:, 0].real, pts.dg_w[:, 1]
    d_fv0, d_fv1 = pts.dg_v[:, 0].real, pts.dg_v[:, 1]
    # Modal forces (2.38) through (5.16): mode c collects W G_w1 - i Vt G_v1 of each ring.
    rotor = area * surface.w_r, -1j * area * surface.vt_r
    stator = -faces * area * surface.w_s, 1j * faces * area * surface.vt_s
    shear = periodic_derivative(pts.v_c, omega)
    loss_shear = faces * area @ np.mean(shear * pts.f_v, axis=1)
    contact_area = area @ pts.contact
    out_profiles = None
    if profiles:
        n_steps = pts.f_w.shape[1]
        phase = np.pi + TWO_PI * np.arange(n_steps) / n_steps
        amp, p, q, height = x[:4]
        out_profiles = {
            "phase": phase, "r": surface.r.copy(),
            "w_s": surface.w_s[:, None] * amp * np.cos(phase),
            "w_r": surface.w_r[:, None] * (p * np.cos(phase) - q * np.sin(phase)) + height,
            "f_w": pts.f_w, "f_max": interface.mu * pts.f_w, "f_v": pts.f_v, "v_c": pts.v_c,
            "stick": pts.sticking,
        }
    return ContactResponse(
        stator_force=complex(stator[0] @ fw1 + stator[1] @ fv1),
        rotor_force=complex(rotor[0] @ fw1 + rotor[1] @ fv1),
        axial_force=float(area @ fw0.real), torque=float(faces * (area * surface.r) @ fv0.real),
        d_stator_force=stator[0] @ d_fw1 + stator[1] @ d_fv1,
        d_rotor_force=rotor[0] @ d_fw1 + rotor[1] @ d_fv1,
        d_axial_force=area @ d_fw0, d_torque=faces * (area * surface.r) @ d_fv0,
        loss_normal=float(faces * area @ pts.normal_power), loss_shear=float(loss_shear),
        loss_friction=float(faces * area @ pts.friction_power),
        contact_fraction=float(contact_area / area.sum()),
        stick_fraction=float(area @ pts.stick / contact_area) if contact_area > 0 else 0.0,
        profiles=out_profiles,
    )
