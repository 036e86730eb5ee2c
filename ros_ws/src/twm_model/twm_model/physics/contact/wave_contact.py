"""Contact response to a prescribed stator wave with the rotor and its height in equilibrium.

The transient model (``transient.py``) carries the stator wave as a slowly varying envelope and the rotor
speed as a state; what it needs from the contact at each instant is the steady-state response for the
present stator wave and speed, with the rotor's modal states and height slaved (rotor modes far from the
drive frequency respond quasi-statically; the axial contact stiffness makes h_r settle in microseconds).

A stator pair (Z_c, Z_s) splits into forward and backward waves a± = (Z_c ± iZ_s)/2 (DESIGN.md). By the
rotation and time-shift invariance of an axisymmetric contact, the modal contact forces in that basis are
F± = k±(|a₊|, |a₋|, Ω) a± with complex k± that depend on the magnitudes only; so are the rotor's waves,
b± = r± a±. :func:`solve` computes k±, r±, the torque, the rotor height and the contact losses for a
forward-dominant wave a₊ = A, a₋ = ρA (0 ≤ ρ ≤ 1) at rotor speed Ω, on the fundamental (the harmonics of
a non-ideal wave are dropped, as in the transient model that uses this).
"""

from dataclasses import dataclass

import numpy as np

from ..steady_state import newton, nonideal_solver
from . import ideal_wave, nonideal_wave
from .nonideal_wave import WaveGrid

#: The rotor unknowns (Re/Im of Z_rc, Z_rs) and h_r in the non-ideal layout for one order.
_ROTOR = np.array([4, 5, 6, 7, 8])
#: Backward amplitude ratio used for k₋ of an ideal wave (the limit ρ → 0).
RHO_LIMIT = 1e-3
FUNDAMENTAL = WaveGrid((1,), 50, 250)


@dataclass(frozen=True)
class WaveContact:
    """Contact response to a stator wave (forward-dominant frame; ``torque`` < 0 drives toward -θ).

    Attributes
    ----------
    k_forward, k_backward : complex
        F₊/a₊ and F₋/a₋: modal contact force on the stator per unit wave amplitude [N kg^-1 m^-1]
        (stiffness-like; two faces included when two-sided).
    r_forward, r_backward : complex
        Rotor wave per stator wave, b±/a± [-].
    torque : float
        Interface torque on the rotor(s) [N m].
    height : float
        Rotor height h_r [m].
    loss_normal, loss_shear, loss_friction, loss_rotor : float
        Polymer normal and shear, friction and rotor vibration losses, all faces [W].
    contact_fraction, stick_fraction : float
    converged : bool
    state : ndarray
        Non-ideal unknown vector at the solution (warm start for neighbours).
    """

    k_forward: complex
    k_backward: complex
    r_forward: complex
    r_backward: complex
    torque: float
    height: float
    loss_normal: float
    loss_shear: float
    loss_friction: float
    loss_rotor: float
    contact_fraction: float
    stick_fraction: float
    converged: bool
    state: np.ndarray


def stator_pair(amplitude, rho):
    """(Z_c, Z_s) of a forward wave A plus a backward wave ρA, both real at t = 0."""
    plus, minus = amplitude, rho * amplitude
    return np.array([plus + minus, -1j * (plus - minus)])


def problem(surface, interface, lam_r, omega, preload, grid=FUNDAMENTAL):
    """A :class:`~.nonideal_solver.NonIdealProblem` whose stator rows are unused (no drive forcing)."""
    return nonideal_solver.NonIdealProblem(
        lam_s=np.zeros(2, complex), lam_r=np.asarray(lam_r, complex), forcing=np.zeros((1, 2), complex),
        omega=omega, surface=surface, interface=interface, preload=preload, load_torque=0.0, direction=1,
        grid=grid, gamma=0.0)


def initial_state(prob, amplitude, rho, speed):
    """Rotor at rest in shape, height pressing the static preload into the polymer."""
    k_n = prob.interface.k_n
    height = -prob.preload / (k_n * prob.surface.area_weight.sum())
    return nonideal_solver.pack(stator_pair(amplitude, rho), np.zeros(2), height, speed)


def _rotor_equations(prob, x, jacobian):
    """Rotor modal balance and axial force balance (2.66) of the unknowns ``x`` and, if asked, their
    derivatives with respect to the rotor states and h_r (only those five are carried through the march)."""
    kin, pts = prob.kinematics
    resp = nonideal_wave.evaluate(x, kin, pts, prob.surface, prob.interface, prob.omega,
                                  jacobian=_ROTOR if jacobian else False)
    k_r = prob.lam_r - prob.omega**2
    zr = x[4:8:2] + 1j * x[5:8:2]
    modal = k_r * zr - resp.rotor_force[0]
    res = np.array([modal[0].real, modal[0].imag, modal[1].real, modal[1].imag, resp.axial_force - prob.preload])
    if not jacobian:
        return res, None, resp
    d = -resp.d_rotor_force[0]  # (2 modes, 5)
    jac = np.empty((5, 5))
    jac[0:4:2], jac[1:4:2] = d.real, d.imag
    for b in range(2):
        jac[2 * b, 2 * b] += k_r[b].real
        jac[2 * b + 1, 2 * b] += k_r[b].imag
        jac[2 * b, 2 * b + 1] -= k_r[b].imag
        jac[2 * b + 1, 2 * b + 1] += k_r[b].real
    jac[4] = resp.d_axial_force
    return res, jac, resp


def solve(prob, amplitude, rho, speed, x0=None, tol=1e-9, max_iter=30):
    """Slaved rotor and height for a given stator wave and speed (:func:`~..steady_state.newton.solve` on
    5 unknowns).

    Parameters
    ----------
    prob : NonIdealProblem
        From :func:`problem`.
    amplitude : float
        Forward stator amplitude A = |a₊| [m kg^½], > 0.
    rho : float
        |a₋|/|a₊| in [0, 1]; 0 is evaluated at :data:`RHO_LIMIT` for k₋.
    speed : float
        Rotor speed Ω [rad/s] (forward frame: negative when the wave drives the rotor).
    x0 : ndarray, optional
        Warm start (a neighbour's ``state``); its stator part and speed are replaced.

    Returns
    -------
    WaveContact
    """
    rho_eval = max(rho, RHO_LIMIT)
    x = initial_state(prob, amplitude, rho_eval, speed) if x0 is None else np.array(x0, float)
    x[:4] = nonideal_solver.pack(stator_pair(amplitude, rho_eval), np.zeros(2), 0.0, 0.0)[:4]
    x[-1] = speed
    height_scale = prob.preload / (prob.interface.k_n * prob.surface.area_weight.sum())
    x_scale = np.array([amplitude] * 4 + [height_scale])
    force = max(abs(prob.lam_r[0] - prob.omega**2) * amplitude, 1e-30)
    r_scale = np.array([force] * 4 + [prob.preload])

    def equations(sub, jacobian):
        full = x.copy()
        full[_ROTOR] = sub
        return _rotor_equations(prob, full, jacobian)

    out = newton.solve(equations, x[_ROTOR], x_scale, r_scale, tol=tol, max_iter=max_iter)
    x[_ROTOR] = out.x
    resp = out.response
    plus, minus = amplitude, rho_eval * amplitude
    fs = resp.stator_force[0]
    f_plus, f_minus = 0.5 * (fs[0] + 1j * fs[1]), 0.5 * (fs[0] - 1j * fs[1])
    zr = x[4:8:2] + 1j * x[5:8:2]
    b_plus, b_minus = 0.5 * (zr[0] + 1j * zr[1]), 0.5 * (zr[0] - 1j * zr[1])
    faces = prob.surface.faces
    loss_rotor = faces * prob.omega * float(np.mean(prob.lam_r.imag)) * 0.5 * float(np.sum(np.abs(zr) ** 2))
    return WaveContact(
        k_forward=complex(f_plus / plus), k_backward=complex(f_minus / minus),
        r_forward=complex(b_plus / plus), r_backward=complex(b_minus / minus), torque=resp.torque,
        height=float(x[-2]), loss_normal=resp.loss_normal, loss_shear=resp.loss_shear,
        loss_friction=resp.loss_friction, loss_rotor=loss_rotor, contact_fraction=resp.contact_fraction,
        stick_fraction=resp.stick_fraction, converged=out.converged, state=x)


def solve_ideal(prob, kin, amplitude, speed, y0=None, tol=1e-9, max_iter=30):
    """:func:`solve` for a pure forward wave (ρ = 0) on the one-trajectory-per-radius kinematics of
    :mod:`.ideal_wave` (5.1.3): the same equations, ~25x cheaper; no backward-wave response.

    Parameters
    ----------
    prob : ideal_solver.IdealProblem
        Supplies surface, interface, ω, λ_r and the preload.
    kin : contact.Kinematics
        ``prob.kinematics``.
    amplitude, speed : float
        Forward stator amplitude A [m kg^½] and rotor speed Ω [rad/s] (negative when motoring).
    y0 : array_like, optional
        (p, q, h_r) warm start; default rotor at rest in shape, static preload compression.

    Returns
    -------
    WaveContact
        With k_backward and r_backward set to NaN; ``state`` = (p, q, h_r).
    """
    surface = prob.surface
    height_scale = prob.preload / (prob.interface.k_n * surface.area_weight.sum())
    y = np.array([0.0, 0.0, -height_scale] if y0 is None else y0, float)
    k_r = prob.lam_r - prob.omega**2
    scale = np.array([amplitude, amplitude, height_scale])
    r_scale = np.array([abs(k_r) * amplitude] * 2 + [prob.preload])

    def equations(y, _):
        resp = ideal_wave.evaluate((amplitude, y[0], y[1], y[2], speed), kin, surface, prob.interface, prob.omega)
        rot = k_r * (y[0] + 1j * y[1]) - resp.rotor_force
        res = np.array([rot.real, rot.imag, resp.axial_force - prob.preload])
        d = -resp.d_rotor_force[1:4]
        jac = np.array([[k_r.real + d[0].real, -k_r.imag + d[1].real, d[2].real],
                        [k_r.imag + d[0].imag, k_r.real + d[1].imag, d[2].imag],
                        list(resp.d_axial_force[1:4])])
        return res, jac, resp

    out = newton.solve(equations, y, scale, r_scale, tol=tol, max_iter=max_iter)
    y, resp, converged = out.x, out.response, out.converged
    faces = surface.faces
    rotor = y[0] + 1j * y[1]
    loss_rotor = faces * prob.omega * float(prob.lam_r.imag) * abs(rotor) ** 2  # both modes: |Z|² = 2|a|²
    return WaveContact(
        k_forward=complex(resp.stator_force / amplitude), k_backward=complex(np.nan, np.nan),
        r_forward=complex(rotor / amplitude), r_backward=complex(np.nan, np.nan), torque=resp.torque,
        height=float(y[2]), loss_normal=resp.loss_normal, loss_shear=resp.loss_shear,
        loss_friction=resp.loss_friction, loss_rotor=loss_rotor, contact_fraction=resp.contact_fraction,
        stick_fraction=resp.stick_fraction, converged=converged, state=y)
