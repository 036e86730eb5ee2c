"""Harmonic-balance solution of the ideal traveling-wave motor (thesis 2.2.5-2.2.7, 5.17).

For an ideal wave the thesis's ten real unknowns (complex modal states of the stator and rotor pairs, rotor
height and speed) lie in the invariant subspace Z_s = -i Z_c of each pair, where they reduce exactly to six:
the forward amplitudes of stator and rotor, h_r and Ω. Time-shift invariance fixes one more phase: the
stator amplitude A is taken real and the phase ψ of the drive forcing relative to it becomes the unknown.
The residual (2.76), reduced by (5.17), is

    (λ_s - ω²) A - |P| e^{iψ} - F_s(A, a_r, h_r, Ω) = 0
    (λ_r - ω²) a_r            - F_r(A, a_r, h_r, Ω) = 0
    <f_int> - f_preload = 0,   <τ_int> - τ_load - γ_ω Ω = 0          (2.66)

solved by the shared Newton iteration (:mod:`.newton`) with the Jacobian carried through the contact time
march.
"""

from dataclasses import dataclass, replace
from functools import cached_property

import numpy as np
from scipy.optimize import brentq

from ..contact import ideal_wave
from . import newton

#: Default relative size of the numerical rotational damping γ_ω of (2.40): γ_ω Ω at the free-wave
#: surface speed is this fraction of the friction-limited torque (thesis: negligible, <0.1 % of metrics).
GAMMA_FRACTION = 1e-4


@dataclass(frozen=True)
class IdealProblem:
    """One ideal-wave operating point in modal form (forward wave, positive forcing direction).

    Attributes
    ----------
    lam_s, lam_r : complex
        Degenerate stator and rotor eigenvalues λ [rad^2/s^2] (complex: material loss).
    forcing : complex
        Forward-wave modal drive forcing P = (Θ̃V)_c [N kg^-½]; only |P| matters.
    omega : float
        Drive angular frequency [rad/s].
    surface : ideal_wave.ContactSurface
    interface : contact.Interface
    preload : float
        Axial preload per face [N].
    load_torque : float
        Load torque on the shaft, opposing the wave-driven direction [N m].
    gamma : float or None
        Numerical rotational damping γ_ω [N m s/rad]; None chooses it from GAMMA_FRACTION.
    n_steps : int
        Time steps per period of the contact march.
    """

    lam_s: complex
    lam_r: complex
    forcing: complex
    omega: float
    surface: ideal_wave.ContactSurface
    interface: object
    preload: float
    load_torque: float = 0.0
    gamma: float = None
    n_steps: int = 250

    @cached_property
    def kinematics(self):
        """Contact kinematics on the march grid (depends only on surface, ω and n_steps)."""
        return ideal_wave.kinematics(self.surface, self.omega, self.n_steps)

    @cached_property
    def free_amplitude(self):
        """Uncoupled stator response |P| / |λ_s - ω²| [m kg^½] (2.65 without contact)."""
        return abs(self.forcing) / abs(self.lam_s - self.omega**2)

    @cached_property
    def friction_torque(self):
        """Torque if the whole preload slid at the mean contact radius, μ f r [N m] (3.11)."""
        return friction_torque(self.surface, self.interface.mu, self.preload)

    @cached_property
    def surface_speed(self):
        """Rotor speed matching the free wave's crest velocity at the mean radius [rad/s] (negative)."""
        return crest_speed(self.surface, self.omega, self.free_amplitude)

    @cached_property
    def damping(self):
        """γ_ω [N m s/rad]."""
        if self.gamma is not None:
            return self.gamma
        return default_damping(self.surface, self.interface.mu, self.preload, self.omega, self.free_amplitude)


def friction_torque(surface, mu, preload):
    """Torque if the whole preload slid at the mean contact radius, μ f r, all faces [N m] (3.11)."""
    return surface.faces * mu * preload * surface.mean_radius


def crest_speed(surface, omega, amplitude):
    """Rotor speed matching the crest velocity of a forward wave of modal amplitude ``amplitude`` at the
    mean contact radius [rad/s]; negative, since the forward wave turns the rotor toward -θ."""
    vt = np.interp(surface.mean_radius, surface.r, surface.vt_s)
    return -omega * vt * amplitude / surface.mean_radius


def default_damping(surface, mu, preload, omega, amplitude):
    """γ_ω making γ_ω Ω at the free wave's crest speed GAMMA_FRACTION of μ f r [N m s/rad]."""
    speed = abs(crest_speed(surface, omega, amplitude))
    return GAMMA_FRACTION * friction_torque(surface, mu, preload) / max(speed, 1e-12)


@dataclass(frozen=True)
class IdealSolution:
    """Converged (or failed) ideal-wave state.

    Attributes
    ----------
    amplitude : float
        Stator forward amplitude A [m kg^½] (real; the stator wave defines the phase reference).
    forcing_phase : float
        Phase ψ of the drive forcing relative to the stator wave [rad].
    rotor : complex
        Rotor forward amplitude a_r [m kg^½] relative to the stator wave.
    height, speed : float
        Rotor height h_r [m] and speed Ω [rad/s] (negative: opposite to the forward wave).
    response : ideal_wave.ContactResponse
        Contact response at the solution.
    converged : bool
    iterations : int
    residual : float
        Final scaled residual norm.
    message : str
    """

    amplitude: float
    forcing_phase: float
    rotor: complex
    height: float
    speed: float
    response: object
    converged: bool
    iterations: int
    residual: float
    message: str

    @property
    def x(self):
        """Contact state vector (A, p, q, h_r, Ω)."""
        return np.array([self.amplitude, self.rotor.real, self.rotor.imag, self.height, self.speed])


def residual(problem, y, profiles=False):
    """Unscaled residual (6,) and Jacobian (6, 6) at y = (A, ψ, p, q, h_r, Ω)."""
    amp, psi, p, q, height, speed = y
    pr = problem
    resp = ideal_wave.evaluate((amp, p, q, height, speed), pr.kinematics, pr.surface, pr.interface,
                               pr.omega, profiles=profiles)
    k_s = pr.lam_s - pr.omega**2
    k_r = pr.lam_r - pr.omega**2
    drive = abs(pr.forcing) * np.exp(1j * psi)
    rotor = p + 1j * q
    r_s = k_s * amp - drive - resp.stator_force
    r_r = k_r * rotor - resp.rotor_force
    res = np.array([r_s.real, r_s.imag, r_r.real, r_r.imag, resp.axial_force - pr.preload,
                    resp.torque + pr.load_torque - pr.damping * speed])
    # Columns: A, ψ, p, q, h, Ω; contact derivatives come in the order A, p, q, h, Ω.
    cols = [0, 2, 3, 4, 5]
    d_s = np.zeros(6, complex)
    d_s[cols] = -resp.d_stator_force
    d_s[0] += k_s
    d_s[1] = -1j * drive
    d_r = np.zeros(6, complex)
    d_r[cols] = -resp.d_rotor_force
    d_r[2] += k_r
    d_r[3] += 1j * k_r
    jac = np.zeros((6, 6))
    jac[0], jac[1], jac[2], jac[3] = d_s.real, d_s.imag, d_r.real, d_r.imag
    jac[4, cols] = resp.d_axial_force
    jac[5, cols] = resp.d_torque
    jac[5, 5] -= pr.damping
    return res, jac, resp


def _scales(problem):
    """Unknown and residual scales: unknowns x = s_x·y_scaled, residual r = s_r·r_scaled."""
    amp = problem.free_amplitude
    force = max(abs(problem.forcing), 1e-30)
    height = problem.preload / (problem.interface.k_n * problem.surface.area_weight.sum())
    x_scale = np.array([amp, 1.0, amp, amp, max(height, 1e-12), max(abs(problem.surface_speed), 1e-9)])
    r_scale = np.array([force, force, force, force, problem.preload, problem.friction_torque])
    return x_scale, r_scale


def initial_guess(problem):
    """Start from the uncoupled response (2.2.7): free stator wave, rigid rotor, preload balanced.

    The rotor height balances the preload against the normal pressure of the free wave alone; the speed
    starts just below the free wave's crest speed.
    """
    amp = problem.free_amplitude
    psi = float(np.angle(problem.lam_s - problem.omega**2))
    s = problem.surface
    kin = problem.kinematics
    k_n, c_n = problem.interface.k_n, problem.interface.c_n
    last = slice(problem.n_steps, None)
    overlap0 = (s.w_s[:, None] * amp) * kin.time_fn[0, last]
    rate0 = -(problem.omega * s.w_s[:, None] * amp) * kin.time_fn[1, last]

    def axial(height):
        trial = k_n * (overlap0 - height) + c_n * rate0
        pressure = np.where((overlap0 > height) & (trial > 0.0), trial, 0.0)
        return s.area_weight @ pressure.mean(axis=1) - problem.preload

    top = float(np.max(overlap0))
    static = problem.preload / (k_n * s.area_weight.sum())  # uniform compression carrying the preload
    low = float(np.min(overlap0)) - 4.0 * static
    height = brentq(axial, low, top)
    return np.array([amp, psi, 0.0, 0.0, height, 0.9 * problem.surface_speed])


def solve(problem, y0=None, tol=1e-9, max_iter=40):
    """Newton's method (:func:`.newton.solve`) on the scaled residual.

    Parameters
    ----------
    problem : IdealProblem
    y0 : array_like, shape (6,), optional
        Start (A, ψ, p, q, h_r, Ω); default :func:`initial_guess` (cold start).
    tol : float
        Convergence tolerance on the max-norm of the scaled residual.
    max_iter : int

    Returns
    -------
    IdealSolution
        ``converged`` is False when no solution was found from this start; a speed on the wrong side of
        zero (the rotor dragged backward) is reported as not converged too: the load exceeds what the
        contact can carry (a stall indicator, as the thesis's 100 V_p case above ~70 N cm).
    """
    x_scale, r_scale = _scales(problem)
    y = np.array(initial_guess(problem) if y0 is None else y0, dtype=float)
    out = newton.solve(lambda x, _: residual(problem, x), y, x_scale, r_scale, tol=tol, max_iter=max_iter,
                       admissible=lambda x: x[0] > 0.0)
    y, message = out.x, out.message
    if message == "line search failed":
        message = "no steady state found from this start (line search failed)"
    converged = out.converged and (problem.load_torque <= 0.0 or y[5] < 0.0)
    if out.converged and not converged:
        message = "rotor driven backward: load exceeds the contact's capacity"
    return IdealSolution(amplitude=float(y[0]), forcing_phase=float(y[1]), rotor=complex(y[2], y[3]),
                         height=float(y[4]), speed=float(y[5]), response=out.response, converged=bool(converged),
                         iterations=out.iterations, residual=out.norm, message=message)


def solve_by_preload(problem, start=0.05, max_halvings=6):
    """Continuation in preload from a light touch, where the uncoupled start is nearly exact (2.2.7).

    Load torque and numerical damping scale with the preload, so the problem keeps its proportions. With
    strong contact (two faces, stiff polymer) the motor can have a second steady state at full contact with
    the rotor stuck; following the preload up from a light touch stays on the running branch.
    """
    gamma = problem.damping
    fraction, step, y = start, start, None
    sol = None
    while True:
        scaled = replace(problem, preload=fraction * problem.preload,
                         load_torque=fraction * problem.load_torque, gamma=fraction * gamma)
        trial = solve(scaled, y)
        if trial.converged:
            sol, y = trial, state_vector(trial)
            if fraction >= 1.0:
                return sol
            step = min(2.0 * step, 0.5)
            fraction = min(1.0, fraction + step)
        else:
            if y is None or max_halvings == 0:
                return trial
            max_halvings -= 1
            fraction -= 0.5 * step
            step *= 0.5


def solve_with_profiles(problem, solution):
    """Re-evaluate a solution with the Figure 5.5 contact profiles attached."""
    y = np.array([solution.amplitude, solution.forcing_phase, solution.rotor.real, solution.rotor.imag,
                  solution.height, solution.speed])
    _, _, resp = residual(problem, y, profiles=True)
    return replace(solution, response=resp)


def state_vector(solution):
    """Solver unknowns (A, ψ, p, q, h_r, Ω) of a solution, for warm starts."""
    return np.array([solution.amplitude, solution.forcing_phase, solution.rotor.real, solution.rotor.imag,
                     solution.height, solution.speed])
