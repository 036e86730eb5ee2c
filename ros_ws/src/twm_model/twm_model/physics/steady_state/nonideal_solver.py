"""Harmonic balance of the general, non-ideal traveling-wave motor (thesis 2.2.5-2.2.7, 5.1.1, 5.1.3).

The residual is (2.76) with Fourier series truncated to the odd orders of a :class:`~.nonideal_wave.WaveGrid`:

    (Λ_s - n²ω² I) Z_s⁽ⁿ⁾ - Θ̃ V⁽ⁿ⁾ - F_s⁽ⁿ⁾ = 0,    (Λ_r - n²ω² I) Z_r⁽ⁿ⁾ - F_r⁽ⁿ⁾ = 0
    <f_int> - f_preload = 0,    <τ_int> - d τ_load - γ_ω Ω = 0          (2.66)

with split, complex eigenvalues Λ = diag(λ_c, λ_s) (5.10), solved by the shared iteration of
:mod:`.newton`: Newton steps with the Jacobian carried through the contact march, Broyden's update between
Jacobian evaluations (a warm start reuses the neighbour's Jacobian). The thesis's fsolve took ~30 min a point
and often failed; :func:`solve_path` reaches hard cases by continuation from the ideal solution.
"""

from dataclasses import dataclass
from functools import cached_property

import numpy as np

from ..contact import nonideal_wave
from ..contact.nonideal_wave import PER_ORDER
from . import newton


@dataclass(frozen=True)
class NonIdealProblem:
    """One operating point in modal form.

    Attributes
    ----------
    lam_s, lam_r : ndarray, shape (2,), complex
        Eigenvalues of modes (c, s) of stator and rotor [rad^2/s^2].
    forcing : ndarray, shape (n_orders, 2), complex
        Modal drive forcing Θ̃ V⁽ⁿ⁾ per kept order [N kg^-½].
    omega : float
        Drive angular frequency [rad/s].
    surface : ideal_wave.ContactSurface
    interface : contact.Interface
    preload : float
        Axial preload per face [N].
    load_torque : float
        Load torque [N m] opposing the direction ``direction``.
    direction : int
        +1 or -1: the direction of motion the drive intends (sign of sin(phase_b) for a standard drive).
    grid : nonideal_wave.WaveGrid
    gamma : float
        Numerical rotational damping γ_ω [N m s/rad] (2.40).
    """

    lam_s: np.ndarray
    lam_r: np.ndarray
    forcing: np.ndarray
    omega: float
    surface: object
    interface: object
    preload: float
    load_torque: float
    direction: int
    grid: nonideal_wave.WaveGrid
    gamma: float

    @cached_property
    def _kin(self):
        return nonideal_wave.kinematics(self.surface, self.omega, self.grid)

    @property
    def kinematics(self):
        """Contact kinematics and points (depend on surface, ω and grid only)."""
        return self._kin

    @property
    def orders(self):
        return np.asarray(self.grid.orders)

    def stiffness(self):
        """Dynamic stiffness (λ - n²ω²) per order and mode, stator and rotor, shape (n_orders, 2)."""
        n2w2 = (self.orders * self.omega)[:, None] ** 2
        return self.lam_s[None, :] - n2w2, self.lam_r[None, :] - n2w2


@dataclass(frozen=True)
class NonIdealSolution:
    """Converged (or failed) multi-harmonic state.

    Attributes
    ----------
    x : ndarray, shape (n_dof,)
        Unknowns in the layout of :mod:`.nonideal_wave`.
    response : nonideal_wave.WaveResponse
    jacobian : ndarray or None
        Scaled Jacobian (or its Broyden estimate) at the last iterate, reusable for warm starts.
    converged : bool
    iterations, jacobian_evaluations : int
    residual : float
        Scaled residual max-norm.
    message : str
    """

    x: np.ndarray
    response: object
    jacobian: np.ndarray
    converged: bool
    iterations: int
    jacobian_evaluations: int
    residual: float
    message: str

    def stator(self, n_orders):
        """Stator modal coefficients, shape (n_orders, 2), complex."""
        z = self.x[:-2].reshape(n_orders, PER_ORDER)
        return np.stack([z[:, 0] + 1j * z[:, 1], z[:, 2] + 1j * z[:, 3]], axis=1)

    def rotor(self, n_orders):
        """Rotor modal coefficients, shape (n_orders, 2), complex."""
        z = self.x[:-2].reshape(n_orders, PER_ORDER)
        return np.stack([z[:, 4] + 1j * z[:, 5], z[:, 6] + 1j * z[:, 7]], axis=1)

    @property
    def height(self):
        return float(self.x[-2])

    @property
    def speed(self):
        return float(self.x[-1])


def pack(stator, rotor, height, speed):
    """Unknown vector from modal coefficients (n_orders, 2) of stator and rotor, h_r and Ω."""
    stator, rotor = np.atleast_2d(stator), np.atleast_2d(rotor)
    blocks = [np.stack([stator[:, 0].real, stator[:, 0].imag, stator[:, 1].real, stator[:, 1].imag,
                        rotor[:, 0].real, rotor[:, 0].imag, rotor[:, 1].real, rotor[:, 1].imag], axis=1)]
    return np.concatenate([blocks[0].ravel(), [height, speed]])


def residual(problem, x, jacobian=True):
    """Residual (n_dof,) and, if asked, the Jacobian (n_dof, n_dof) of (2.76), unscaled."""
    kin, pts = problem.kinematics
    resp = nonideal_wave.evaluate(x, kin, pts, problem.surface, problem.interface, problem.omega, jacobian)
    n_o = len(problem.grid.orders)
    k_s, k_r = problem.stiffness()
    z = x[:-2].reshape(n_o, PER_ORDER)
    zs = z[:, 0:4:2] + 1j * z[:, 1:4:2]
    zr = z[:, 4:8:2] + 1j * z[:, 5:8:2]
    r_s = k_s * zs - problem.forcing - resp.stator_force
    r_r = k_r * zr - resp.rotor_force
    modal = np.concatenate([r_s, r_r], axis=1)  # (n_o, 4) complex in the unknowns' order
    res = np.empty(x.size)
    res[:-2] = np.stack([modal.real, modal.imag], axis=2).ravel()
    speed = x[-1]
    res[-2] = resp.axial_force - problem.preload
    res[-1] = resp.torque - problem.direction * problem.load_torque - problem.gamma * speed
    if not jacobian:
        return res, None, resp
    n = x.size
    d_modal = -np.concatenate([resp.d_stator_force, resp.d_rotor_force], axis=1)  # (n_o, 4, n)
    jac = np.empty((n, n))
    jac[:-2] = np.stack([d_modal.real, d_modal.imag], axis=2).reshape(n - 2, n)
    k = np.concatenate([k_s, k_r], axis=1)  # (n_o, 4)
    for h in range(n_o):
        for b in range(4):
            row = PER_ORDER * h + 2 * b
            jac[row, row] += k[h, b].real
            jac[row + 1, row] += k[h, b].imag
            jac[row, row + 1] -= k[h, b].imag
            jac[row + 1, row + 1] += k[h, b].real
    jac[-2] = resp.d_axial_force
    jac[-1] = resp.d_torque
    jac[-1, -1] -= problem.gamma
    return res, jac, resp


def scales(problem, amplitude, speed_scale):
    """Unknown and residual scales from a modal amplitude [m kg^½] and a speed [rad/s]."""
    n_o = len(problem.grid.orders)
    force = max(float(np.abs(problem.forcing[0]).max()), 1e-30)
    area = problem.surface.area_weight.sum()
    height = problem.preload / (problem.interface.k_n * area)
    torque = problem.surface.faces * problem.interface.mu * problem.preload * problem.surface.mean_radius
    x_scale = np.concatenate([np.full(PER_ORDER * n_o, amplitude), [max(height, 1e-12), max(speed_scale, 1e-9)]])
    r_scale = np.concatenate([np.full(PER_ORDER * n_o, force), [problem.preload, torque]])
    return x_scale, r_scale


def solve(problem, x0, x_scale, r_scale, jacobian=None, tol=1e-8, max_iter=60):
    """Newton/Broyden iteration (:func:`.newton.solve`) on the scaled residual.

    Parameters
    ----------
    problem : NonIdealProblem
    x0 : ndarray
        Start (unknown layout of :mod:`.nonideal_wave`).
    x_scale, r_scale : ndarray
        Unknown and residual scales (:func:`scales`).
    jacobian : ndarray, optional
        A scaled Jacobian to start Broyden from (e.g. a neighbouring solution's); default: evaluate one.
    tol : float
        Tolerance on the max-norm of the scaled residual.

    Returns
    -------
    NonIdealSolution
        A converged speed on the wrong side of zero for the intended direction is reported as not
        converged: the load exceeds what the contact can carry (stall).
    """
    out = newton.solve(lambda x, jac: residual(problem, x, jac), x0, x_scale, r_scale, jacobian=jacobian,
                       broyden=True, tol=tol, max_iter=max_iter)
    x, message = out.x, out.message
    converged = out.converged and (problem.load_torque <= 0.0 or problem.direction * x[-1] > 0.0)
    if out.converged and not converged:
        message = "rotor driven backward: load exceeds the contact's capacity"
    return NonIdealSolution(x=x, response=out.response, jacobian=out.jacobian, converged=bool(converged),
                            iterations=out.iterations, jacobian_evaluations=out.jacobian_evaluations,
                            residual=out.norm, message=message)


def reorder(x, old_orders, new_orders):
    """Unknowns re-expressed on another set of orders (orders not in ``old_orders`` start at zero)."""
    old = {n: h for h, n in enumerate(old_orders)}
    z_old = x[:-2].reshape(len(old_orders), PER_ORDER)
    z_new = np.zeros((len(new_orders), PER_ORDER))
    for h, n in enumerate(new_orders):
        if n in old:
            z_new[h] = z_old[old[n]]
    return np.concatenate([z_new.ravel(), x[-2:]])
