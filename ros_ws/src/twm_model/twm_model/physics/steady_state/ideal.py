"""Steady-state operating points and speed-torque curves of a motor under ideal traveling-wave drive.

This is the user-facing side of the ideal-wave model: it turns a :class:`~.drive.Drive` and a load torque
into an :class:`OperatingPoint` with the thesis's performance metrics (2.2.6) and loss breakdown (5.40), and
exposes the steady states as a family in the load torque (:class:`IdealBranch`) for the curves of
:mod:`.curves`.

Sign conventions (DESIGN.md): positive speed is rotation toward +θ; the load torque opposes the motion
the drive produces, so ``load_torque > 0`` is a brake whichever way the motor turns.
"""

import weakref
from dataclasses import dataclass, replace

import numpy as np

from ..contact.ideal_wave import ContactSurface
from ..contact.interface import Interface
from . import ideal_solver, performance

#: A drive is treated as an ideal traveling wave when the minor wave component of its modal forcing is
#: below this fraction of the major one.
IDEAL_TOLERANCE = 1e-9


@dataclass(frozen=True)
class OperatingPoint:
    """A solved steady state (or the report that none exists).

    Attributes
    ----------
    converged : bool
        False when no steady state exists for this load (stall) or the solver failed; the message says which.
    message : str
    speed : float
        Rotor speed [rad/s].
    load_torque : float
        Load torque opposing the motion [N m].
    input_power, output_power : float
        Electrical input (2.75) and mechanical output (2.68) power [W].
    efficiency : float
        output / input [-] (2.67).
    losses : performance.Losses
    stator_modal, rotor_modal : ndarray, shape (2,), complex
        Modal phasors (Z_c, Z_s) relative to phase A's voltage [m kg^½].
    stator_amplitude, rotor_amplitude : float
        Wave amplitude of w at the mean contact radius [m].
    rotor_height : float
        Rigid-body rotor height h_r [m].
    contact_fraction, stick_fraction : float
        Contact and stick fractions of the annulus-period [-].
    currents : ndarray, shape (2,), complex
        Array currents [A] relative to phase A's voltage.
    sensor_voltage : complex or None
        Open-circuit sensor-electrode voltage [V]; None when the motor has none.
    profiles : dict or None
        Contact profiles (Figure 5.5) when requested.
    iterations : int
    residual : float
        Scaled residual max-norm of the final iterate.
    solution : object
        The solver's state (for warm starts).
    orders : tuple of int
        Harmonic orders of the modal states (1 only for the ideal solver).
    stator_harmonics, rotor_harmonics : ndarray, shape (n_orders, 2), complex, or None
        Modal coefficients of every order (non-ideal solver).
    standing_wave_ratio : float
        |a₋| / |a₊| of the stator's fundamental (0 for a pure traveling wave) [-].
    """

    converged: bool
    message: str
    speed: float
    load_torque: float
    input_power: float
    output_power: float
    efficiency: float
    losses: performance.Losses
    stator_modal: np.ndarray
    rotor_modal: np.ndarray
    stator_amplitude: float
    rotor_amplitude: float
    rotor_height: float
    contact_fraction: float
    stick_fraction: float
    currents: np.ndarray
    sensor_voltage: complex
    profiles: dict
    iterations: int
    residual: float
    solution: object = None
    orders: tuple = (1,)
    stator_harmonics: np.ndarray = None
    rotor_harmonics: np.ndarray = None
    standing_wave_ratio: float = 0.0

    @property
    def balance_error(self):
        """Relative closure error of P_in = P_out + Σ losses (5.39) [-]."""
        return abs(self.input_power - self.output_power - self.losses.total) / max(abs(self.input_power), 1e-30)


_SURFACES = {}


def contact_surface(motor, n_radial=7):
    """Radial sampling of the motor's contact annulus (7 points as in 5.1.3), cached per motor object
    (evaluating the Rayleigh-Ritz shapes costs milliseconds)."""
    key = (id(motor), n_radial)
    if key not in _SURFACES:
        c = motor.contact
        _SURFACES[key] = ContactSurface.annulus(c.r_in, c.r_out, motor.stator.surface, motor.rotor.surface,
                                                faces=2 if motor.two_sided else 1, n_radial=n_radial)
        weakref.finalize(motor, _SURFACES.pop, key, None)
    return _SURFACES[key]


def contact_interface(motor, omega):
    """Polymer springs and dampers of the motor at drive angular frequency ``omega`` (2.8)."""
    k_n, c_n, k_t, c_t = motor.contact.springs(omega)
    return Interface(k_n=k_n, c_n=c_n, k_t=k_t, c_t=c_t, mu=motor.contact.mu)


def _wave_forcing(motor, drive):
    """Modal forcing Θ̃V of the drive's fundamental split into forward/backward waves (a± = (Z_c ± iZ_s)/2)."""
    forcing = motor.stator.theta @ drive.phasors()
    forward = 0.5 * (forcing[0] + 1j * forcing[1])
    backward = 0.5 * (forcing[0] - 1j * forcing[1])
    return forward, backward


def ideal_problem(motor, drive, load_torque=0.0, n_radial=7, n_steps=250, surface=None, eigenvalues=None):
    """The :class:`~.ideal_solver.IdealProblem` of ``drive`` and a load, and the wave direction (±1).

    ``eigenvalues`` = (λ_s, λ_r), each shape (2,), overrides the motor's (used by the non-ideal path).

    Direction +1 means the drive excites the forward wave (toward +θ), which turns the rotor toward -θ.
    A backward wave is solved as its mirror image (θ → -θ) and mapped back.

    Raises
    ------
    ValueError
        When the drive is not an ideal traveling wave (unequal amplitudes, phase other than ±π/2, split
        modes or mode rotation): that needs the non-ideal solver.
    """
    lam_s, lam_r = (motor.stator.lam, motor.rotor.lam) if eigenvalues is None else eigenvalues
    if not (np.isclose(lam_s[0], lam_s[1], rtol=1e-12) and np.isclose(lam_r[0], lam_r[1], rtol=1e-12)):
        raise ValueError("split eigenvalues: the ideal solver needs degenerate mode pairs (ideal=True)")
    forward, backward = _wave_forcing(motor, drive)
    major, minor = (forward, backward) if abs(forward) >= abs(backward) else (backward, forward)
    if abs(major) == 0.0:
        raise ValueError("the drive produces no modal forcing (zero voltage)")
    if abs(minor) > IDEAL_TOLERANCE * abs(major):
        raise ValueError(f"the drive is not an ideal traveling wave (standing-wave ratio "
                         f"{abs(minor) / abs(major):.3g}); use the non-ideal solver")
    direction = 1 if abs(forward) >= abs(backward) else -1
    omega = drive.omega
    problem = ideal_solver.IdealProblem(
        lam_s=complex(lam_s[0]), lam_r=complex(lam_r[0]), forcing=complex(major), omega=omega,
        surface=contact_surface(motor, n_radial) if surface is None else surface,
        interface=contact_interface(motor, omega), preload=motor.contact.preload,
        load_torque=float(load_torque), n_steps=n_steps)
    return problem, direction, major


def operating_point(motor, drive, load_torque=0.0, warm=None, profiles=False, n_radial=7, n_steps=250,
                    eigenvalues=None, fallback=True):
    """Solve the ideal-wave steady state (2.76 reduced by 5.17) and its performance.

    Parameters
    ----------
    motor : motor.Motor
        Built with ``ideal=True``.
    drive : drive.Drive
        Equal amplitudes, phase_b = ±π/2.
    load_torque : float
        Torque opposing the motion [N m].
    warm : OperatingPoint, optional
        A neighbouring solution to start from (same motor); default: the uncoupled response (cold start).
        When neither converges, the solution is followed up from a light preload
        (:func:`~.ideal_solver.solve_by_preload`).
    profiles : bool
        Attach the Figure 5.5 contact profiles.
    eigenvalues : tuple of ndarray, optional
        (λ_s, λ_r) overriding the motor's.
    fallback : bool
        When the warm start fails, try the cold starts too. Continuation (curves) turns this off so that a
        curve ends where its branch does (a fold of the speed-torque curve: stall) instead of jumping to
        another branch.

    Returns
    -------
    OperatingPoint
    """
    problem, direction, major = ideal_problem(motor, drive, load_torque, n_radial, n_steps,
                                              eigenvalues=eigenvalues)
    y0 = None
    if warm is not None and warm.solution is not None:
        y0 = ideal_solver.state_vector(warm.solution)
    sol = ideal_solver.solve(problem, y0)
    if not sol.converged and (fallback or y0 is None):
        if y0 is not None:
            cold = ideal_solver.solve(problem)
            sol = cold if cold.converged else sol
        if not sol.converged:
            light = ideal_solver.solve_by_preload(problem)
            sol = light if light.converged else sol
    if profiles:
        sol = ideal_solver.solve_with_profiles(problem, sol)
    return _performance(motor, drive, problem, direction, major, sol)


def _performance(motor, drive, problem, direction, major, sol):
    """Map an ideal solution back to physical phasors and compute metrics (2.67)-(2.75), (5.40)."""
    omega = drive.omega
    # Undo the phase normalisation: the solver's forcing |P| e^{iψ} is the drive's `major` forcing.
    rotation = np.exp(1j * (np.angle(major) - sol.forcing_phase))
    wave = np.array([1.0, -1j * direction])  # forward (1, -i); backward (1, +i)
    stator = sol.amplitude * rotation * wave
    rotor = sol.rotor * rotation * wave
    speed = direction * sol.speed  # solved as a forward wave, which turns the rotor toward -θ
    voltage = drive.phasors()
    s = motor.stator
    faces = 2 if motor.two_sided else 1
    resp = sol.response
    p_em = performance.electromechanical_power(omega, voltage, s.theta, stator)
    p_diel = performance.dielectric_power(omega, voltage, s.cp)
    losses = performance.Losses(
        dielectric=p_diel,
        piezoelectric=performance.piezoelectric_power(omega, voltage, s.theta, stator),
        stator=performance.vibration_power(omega, problem.lam_s, stator),
        rotor=faces * performance.vibration_power(omega, problem.lam_r, rotor),
        polymer_normal=resp.loss_normal, polymer_shear=resp.loss_shear, friction=resp.loss_friction,
        numerical=problem.damping * sol.speed**2,
    )
    p_in = p_em + p_diel
    p_out = -problem.load_torque * sol.speed if sol.converged else 0.0  # sol.speed < 0
    rm = problem.surface.mean_radius
    w_s_mean = float(np.interp(rm, problem.surface.r, problem.surface.w_s))
    w_r_mean = float(np.interp(rm, problem.surface.r, problem.surface.w_r))
    sensor = None
    if s.theta_sensor is not None:
        sensor = complex(performance.sensor_voltage(s.theta_sensor, s.c_sensor, stator))
    return OperatingPoint(
        converged=sol.converged, message=sol.message, speed=speed if sol.converged else 0.0,
        load_torque=problem.load_torque, input_power=p_in, output_power=p_out,
        efficiency=p_out / p_in if p_in > 0 else 0.0, losses=losses, stator_modal=stator, rotor_modal=rotor,
        stator_amplitude=abs(w_s_mean * sol.amplitude), rotor_amplitude=abs(w_r_mean * sol.rotor),
        rotor_height=sol.height, contact_fraction=resp.contact_fraction, stick_fraction=resp.stick_fraction,
        currents=performance.currents(omega, voltage, s.theta, s.cp, stator)[0], sensor_voltage=sensor,
        profiles=resp.profiles, iterations=sol.iterations, residual=sol.residual, solution=sol,
    )


class IdealBranch:
    """The ideal-wave steady states of one motor and drive as a family in the load torque, for
    :mod:`.curves`: residual (2.76 reduced by 5.17) with the load as parameter, scales, and the map of a
    state to its :class:`OperatingPoint`.

    Unknowns y = (A, ψ, p, q, h_r, Ω) of :mod:`.ideal_solver` (forward-wave frame: Ω < 0 when motoring).
    """

    def __init__(self, motor, drive, eigenvalues=None, n_radial=7, n_steps=250):
        self.motor, self.drive, self.eigenvalues = motor, drive, eigenvalues
        self.problem, self.direction, self.major = ideal_problem(motor, drive, 0.0, n_radial, n_steps,
                                                                 eigenvalues=eigenvalues)
        self.friction_torque = self.problem.friction_torque

    def at(self, frequency):
        """The same motor and drive at another drive frequency [Hz]."""
        return IdealBranch(self.motor, replace(self.drive, frequency=frequency), self.eigenvalues,
                           self.problem.surface.r.size, self.problem.n_steps)

    def residual(self, y, load_torque, with_jacobian=True):
        """Residual, d/dy, d/dτ_load and the contact response at unknowns ``y`` and load ``load_torque`` [N m]."""
        res, jac, resp = ideal_solver.residual(self.problem, y)
        res[5] += load_torque
        d_load = np.zeros(6)
        d_load[5] = 1.0
        return res, jac, d_load, resp

    def scales(self, y=None):
        """(unknown scales, load-torque scale [N m], residual scales)."""
        x_scale, r_scale = ideal_solver._scales(self.problem)
        return x_scale, self.friction_torque, r_scale

    @staticmethod
    def motion(y):
        """Speed in the driven direction [rad/s] (> 0 while motoring)."""
        return -float(y[5])

    def solve(self, load_torque, y0=None):
        """State at ``load_torque`` [N m] from ``y0`` (default: cold, then up from a light preload); None
        when no steady state of positive speed was found."""
        problem = replace(self.problem, load_torque=float(load_torque))
        sol = ideal_solver.solve(problem, y0)
        if not sol.converged and y0 is None:
            sol = ideal_solver.solve_by_preload(problem)
        return ideal_solver.state_vector(sol) if sol.converged else None

    def point(self, y, load_torque, response):
        """:class:`OperatingPoint` of a converged state ``y`` at ``load_torque`` [N m]."""
        sol = ideal_solver.IdealSolution(amplitude=float(y[0]), forcing_phase=float(y[1]), rotor=complex(y[2], y[3]),
                                         height=float(y[4]), speed=float(y[5]), response=response,
                                         converged=self.motion(y) > 0.0 or load_torque <= 0.0, iterations=0,
                                         residual=0.0, message="converged")
        problem = replace(self.problem, load_torque=float(load_torque))
        return _performance(self.motor, self.drive, problem, self.direction, self.major, sol)
