"""Steady states under non-ideal waves: phase and amplitude control, split modes, voltage harmonics.

User-facing side of the multi-harmonic model (thesis 2.2.5, 5.1.1, 5.1.3, 5.5.1). A cold point is reached
along a continuation path that the thesis's solver lacked: the ideal solution of the same motor with
degenerate modes and a symmetric drive, then a homotopy that splits the eigenvalues and moves the drive to
its target (amplitudes, phase) on the fundamental alone, then the higher harmonics added at once.
"""

import numpy as np

from ..contact.nonideal_wave import WaveGrid
from ..drive import Drive
from . import ideal as steady_state
from . import ideal_solver, nonideal_solver, performance
from .ideal import OperatingPoint

#: Odd orders 1, 3, 5; 50 points per wavelength; 250 steps per period (the thesis's choices, 5.1.3).
DEFAULT_GRID = WaveGrid()


def drive_direction(drive):
    """Direction of motion the drive intends: sign of sin(phase_b), +1 at 0 or π."""
    return -1 if np.sin(drive.phase_b) < 0 else 1


def problem(motor, drive, load_torque=0.0, grid=DEFAULT_GRID, eigenvalues=None, n_radial=7, surface=None,
            direction=None):
    """The :class:`~.nonideal_solver.NonIdealProblem` of a drive and a load.

    ``eigenvalues`` = (λ_s, λ_r) overrides the motor's (continuation); ``direction`` overrides
    :func:`drive_direction` (the load opposes it).
    """
    lam_s, lam_r = (motor.stator.lam, motor.rotor.lam) if eigenvalues is None else eigenvalues
    forcing = np.array([motor.stator.theta @ drive.phasors(n) for n in grid.orders])
    surface = steady_state.contact_surface(motor, n_radial) if surface is None else surface
    omega = drive.omega
    free = np.abs(forcing[0]).max() / abs(np.mean(lam_s) - omega**2)
    gamma = ideal_solver.default_damping(surface, motor.contact.mu, motor.contact.preload, omega, free)
    return nonideal_solver.NonIdealProblem(
        lam_s=np.asarray(lam_s, complex), lam_r=np.asarray(lam_r, complex), forcing=forcing, omega=omega,
        surface=surface, interface=steady_state.contact_interface(motor, omega), preload=motor.contact.preload,
        load_torque=float(load_torque), direction=drive_direction(drive) if direction is None else direction,
        grid=grid, gamma=gamma)


def from_ideal(op, orders):
    """Non-ideal unknowns from an ideal :class:`~.steady_state.OperatingPoint` (higher orders zero)."""
    x = nonideal_solver.pack(op.stator_modal, op.rotor_modal, op.rotor_height, op.speed)
    return nonideal_solver.reorder(x, (1,), orders)


def _scales(prob, x):
    amp = max(float(np.abs(x[:8]).max()), 1e-15)
    return nonideal_solver.scales(prob, amp, max(abs(x[-1]), 1e-3))


def _blend_drive(ideal, target, s):
    """Drive at homotopy parameter s ∈ [0, 1] between the symmetric start and the target."""
    dphi = np.angle(np.exp(1j * (target.phase_b - ideal.phase_b)))
    return Drive(ideal.amplitude_a + s * (target.amplitude_a - ideal.amplitude_a),
                 ideal.amplitude_b + s * (target.amplitude_b - ideal.amplitude_b), target.frequency,
                 ideal.phase_b + s * dphi, tuple(h for h in target.harmonics) if s == 1.0 else ())


def solve_path(motor, drive, load_torque=0.0, grid=DEFAULT_GRID, n_radial=7, max_halvings=8, start=None):
    """Cold solve by continuation from the ideal solution (see module docstring).

    ``start``: the ideal :class:`~.ideal.OperatingPoint` (degenerate modes, symmetric drive, same load) to start
    from, e.g. one of several no-load branches; default: solved cold.

    Returns
    -------
    solution : nonideal_solver.NonIdealSolution
    prob : nonideal_solver.NonIdealProblem
        The problem at the target.
    path : list of float
        Homotopy parameters visited (for reporting).
    """
    direction = drive_direction(drive)
    lam_s, lam_r = np.asarray(motor.stator.lam), np.asarray(motor.rotor.lam)
    mean_s, mean_r = np.full(2, lam_s.mean()), np.full(2, lam_r.mean())
    amplitude = 0.5 * (drive.amplitude_a + drive.amplitude_b)
    start_drive = Drive.symmetric(amplitude, drive.frequency, direction)
    surface = steady_state.contact_surface(motor, n_radial)
    ideal = start if start is not None else steady_state.operating_point(
        motor, start_drive, load_torque, n_radial=n_radial, eigenvalues=(mean_s, mean_r))
    fundamental = WaveGrid((1,), grid.n_theta, grid.n_steps)
    x = from_ideal(ideal, (1,))
    if not ideal.converged:
        prob = problem(motor, drive, load_torque, grid, surface=surface, direction=direction)
        failed = nonideal_solver.NonIdealSolution(
            x=nonideal_solver.reorder(x, (1,), grid.orders), response=None, jacobian=None, converged=False,
            iterations=0, jacobian_evaluations=0, residual=np.inf,
            message=f"no ideal-wave solution to start from: {ideal.message}")
        return failed, prob, [0.0]
    jac = None
    s, ds, path = 0.0, 1.0, [0.0]
    while s < 1.0:
        s_try = min(1.0, s + ds)
        prob = problem(motor, _blend_drive(start_drive, drive, s_try) if s_try < 1.0 else
                       Drive(drive.amplitude_a, drive.amplitude_b, drive.frequency, drive.phase_b),
                       load_torque, fundamental, eigenvalues=(mean_s + s_try * (lam_s - mean_s),
                                                              mean_r + s_try * (lam_r - mean_r)),
                       surface=surface, direction=direction)
        x_scale, r_scale = _scales(prob, x)
        sol = nonideal_solver.solve(prob, x, x_scale, r_scale, jacobian=jac)
        if sol.converged:
            s, x, jac = s_try, sol.x, sol.jacobian
            path.append(s)
            ds = min(2.0 * ds, 1.0)
        else:
            ds *= 0.5
            jac = None
            if ds < 0.5**max_halvings:
                return sol, prob, path
    if grid.orders == (1,):
        return sol, prob, path
    prob = problem(motor, drive, load_torque, grid, surface=surface, direction=direction)
    x = nonideal_solver.reorder(x, (1,), grid.orders)
    x_scale, r_scale = _scales(prob, x)
    sol = nonideal_solver.solve(prob, x, x_scale, r_scale)
    return sol, prob, path


def operating_point(motor, drive, load_torque=0.0, grid=DEFAULT_GRID, warm=None, n_radial=7, fallback=True):
    """Solve the multi-harmonic steady state of ``motor`` (built with ``ideal=False``) and its performance.

    Parameters
    ----------
    motor : motor.Motor
    drive : drive.Drive
        Any amplitudes and phase; optional odd voltage harmonics (orders not in ``grid`` are ignored).
    load_torque : float
        Torque opposing the intended direction (sign of sin(phase_b)) [N m].
    grid : nonideal_wave.WaveGrid
        Orders (default 1, 3, 5), points per wavelength, steps per period.
    warm : OperatingPoint, optional
        A neighbouring non-ideal solution (same motor and grid) to start from, Jacobian included;
        default: :func:`solve_path` from the ideal solution.
    fallback : bool
        When the warm start fails, take :func:`solve_path` too (continuation turns this off so that a curve
        ends where its branch does).

    Returns
    -------
    steady_state.OperatingPoint
    """
    if warm is not None and warm.solution is not None and tuple(warm.orders) == tuple(grid.orders):
        prob = problem(motor, drive, load_torque, grid, n_radial=n_radial)
        x_scale, r_scale = _scales(prob, warm.solution.x)
        sol = nonideal_solver.solve(prob, warm.solution.x, x_scale, r_scale, jacobian=warm.solution.jacobian)
        if not sol.converged and fallback:
            sol, prob, _ = solve_path(motor, drive, load_torque, grid, n_radial)
    else:
        sol, prob, _ = solve_path(motor, drive, load_torque, grid, n_radial)
    return point(motor, drive, prob, sol)


def point(motor, drive, prob, sol):
    """Performance (2.67)-(2.75), (5.40) of a multi-harmonic solution."""
    orders = prob.grid.orders
    n_o = len(orders)
    omega = prob.omega
    stator, rotor = sol.stator(n_o), sol.rotor(n_o)
    voltage = np.array([drive.phasors(n) for n in orders])
    s = motor.stator
    faces = prob.surface.faces
    resp = sol.response
    if resp is None:  # no state was ever evaluated (failed start): evaluate the last iterate for the report
        resp = nonideal_solver.residual(prob, sol.x, jacobian=False)[2]
    p_em = performance.electromechanical_power(omega, voltage, s.theta, stator, orders)
    p_diel = performance.dielectric_power(omega, voltage, s.cp, orders)
    losses = performance.Losses(
        dielectric=p_diel,
        piezoelectric=performance.piezoelectric_power(omega, voltage, s.theta, stator, orders),
        stator=performance.vibration_power(omega, prob.lam_s, stator, orders),
        rotor=faces * performance.vibration_power(omega, prob.lam_r, rotor, orders),
        polymer_normal=resp.loss_normal, polymer_shear=resp.loss_shear, friction=resp.loss_friction,
        numerical=prob.gamma * sol.speed**2)
    p_in = p_em + p_diel
    p_out = prob.direction * prob.load_torque * sol.speed if sol.converged else 0.0
    sf = prob.surface
    rm = sf.mean_radius
    w_s = float(np.interp(rm, sf.r, sf.w_s))
    w_r = float(np.interp(rm, sf.r, sf.w_r))
    plus = 0.5 * (stator[0, 0] + 1j * stator[0, 1])
    minus = 0.5 * (stator[0, 0] - 1j * stator[0, 1])
    rotor_plus = 0.5 * (rotor[0, 0] + 1j * rotor[0, 1])
    rotor_minus = 0.5 * (rotor[0, 0] - 1j * rotor[0, 1])
    sensor = None
    if s.theta_sensor is not None:
        sensor = complex(performance.sensor_voltage(s.theta_sensor, s.c_sensor, stator[0]))
    major = max(abs(plus), abs(minus))
    return OperatingPoint(
        converged=sol.converged, message=sol.message, speed=sol.speed if sol.converged else 0.0,
        load_torque=prob.load_torque, input_power=p_in, output_power=p_out,
        efficiency=p_out / p_in if p_in > 0 else 0.0, losses=losses, stator_modal=stator[0], rotor_modal=rotor[0],
        stator_amplitude=abs(w_s) * (abs(plus) + abs(minus)),
        rotor_amplitude=abs(w_r) * (abs(rotor_plus) + abs(rotor_minus)), rotor_height=sol.height,
        contact_fraction=resp.contact_fraction, stick_fraction=resp.stick_fraction,
        currents=performance.currents(omega, voltage, s.theta, s.cp, stator, orders)[0], sensor_voltage=sensor,
        profiles=None, iterations=sol.iterations, residual=sol.residual, solution=sol, orders=tuple(orders),
        stator_harmonics=stator, rotor_harmonics=rotor,
        standing_wave_ratio=min(abs(plus), abs(minus)) / major if major > 0 else 0.0,
    )


class NonIdealBranch:
    """The multi-harmonic steady states of one motor and drive as a family in the load torque, for
    :mod:`.curves` (the counterpart of :class:`~.ideal.IdealBranch`); unknowns in the layout of
    :mod:`.nonideal_wave`, Ω signed as the intended direction (:func:`drive_direction`)."""

    def __init__(self, motor, drive, grid=DEFAULT_GRID, n_radial=7):
        self.motor, self.drive, self.grid, self.n_radial = motor, drive, grid, n_radial
        self.problem = problem(motor, drive, 0.0, grid, n_radial=n_radial)
        self.direction = self.problem.direction
        s = self.problem.surface
        self.friction_torque = ideal_solver.friction_torque(s, self.problem.interface.mu, self.problem.preload)
        self._scale_state = None

    def residual(self, x, load_torque, with_jacobian=True):
        """Residual, d/dx, d/dτ_load and the contact response at unknowns ``x`` and load ``load_torque`` [N m]."""
        res, jac, resp = nonideal_solver.residual(self.problem, x, with_jacobian)
        res[-1] -= self.direction * load_torque
        d_load = np.zeros(x.size)
        d_load[-1] = -self.direction
        return res, jac, d_load, resp

    def scales(self, x):
        """(unknown scales, load-torque scale [N m], residual scales) from a state ``x`` (its amplitude and speed)."""
        x_scale, r_scale = _scales(self.problem, x)
        return x_scale, self.friction_torque, r_scale

    def motion(self, x):
        """Speed in the intended direction [rad/s] (> 0 while motoring)."""
        return self.direction * float(x[-1])

    def solve(self, load_torque, x0=None):
        """State at ``load_torque`` [N m] from ``x0`` (default: :func:`solve_path`); None when no steady state of
        positive speed was found."""
        if x0 is None:
            sol, _, _ = solve_path(self.motor, self.drive, load_torque, self.grid, self.n_radial)
        else:
            prob = problem(self.motor, self.drive, load_torque, self.grid, n_radial=self.n_radial)
            x_scale, r_scale = _scales(prob, x0)
            sol = nonideal_solver.solve(prob, x0, x_scale, r_scale)
        return sol.x if sol.converged else None

    def point(self, x, load_torque, response):
        """:class:`~.ideal.OperatingPoint` of a converged state ``x`` at ``load_torque`` [N m]."""
        sol = nonideal_solver.NonIdealSolution(x=np.array(x), response=response, jacobian=None,
                                               converged=self.motion(x) > 0.0 or load_torque <= 0.0, iterations=0,
                                               jacobian_evaluations=0, residual=0.0, message="converged")
        prob = problem(self.motor, self.drive, load_torque, self.grid, n_radial=self.n_radial)
        return point(self.motor, self.drive, prob, sol)


#: Phase [rad] of the near-standing-wave start a sweep restarts from when its branch folds.
STANDING_START = np.deg2rad(5.0)


def phase_sweep(motor, amplitude, frequency, phases, load_torque=0.0, grid=DEFAULT_GRID, max_halvings=6):
    """Steady states along a sweep of phase_b [rad] (continuation in phase), e.g. π/2 → 0 → -π/2.

    Each phase starts from the last converged one; where that fails, the step is halved (up to
    ``max_halvings`` times). Where the branch folds (the contact can hold a mostly traveling and a mostly
    standing wave at the same drive: a hysteresis band in phase), the sweep restarts on the other branch:
    from the ideal traveling wave (:func:`solve_path`), else from the near-standing side
    (±:data:`STANDING_START`), walking to the phase from there. The load opposes each
    drive's intended direction (:func:`drive_direction`).
    """
    def at(phi, warm):
        return operating_point(motor, Drive(amplitude, amplitude, frequency, phi), load_torque, grid, warm=warm,
                               fallback=warm is None)

    points, warm, phi_warm = [], None, None
    for phi in phases:
        op = at(phi, warm)
        if not op.converged and warm is not None:
            op = _walk(at, warm, phi_warm, phi, max_halvings)
            if not op.converged:  # the traveling-wave side: from the ideal solution (solve_path)
                op = at(phi, None)
        if not op.converged:
            near = float(np.copysign(STANDING_START, phi))
            start = at(near, None)
            if start.converged:
                op = start if phi == near else _walk(at, start, near, phi, max_halvings)
        if op.converged:
            warm, phi_warm = op, phi
        points.append(op)
    return points


def _walk(at, warm, phi0, phi1, max_halvings):
    """Continue the converged point ``warm`` at phase phi0 to phi1 [rad] in steps halved on failure; returns
    the point at phi1 (not converged if the steps got shorter than (phi1 - phi0) / 2^max_halvings)."""
    step, phi, op = 0.5 * (phi1 - phi0), phi0, warm
    while True:
        target = phi1 if abs(phi1 - phi) <= abs(step) else phi + step
        trial = at(target, op)
        if trial.converged:
            op, phi = trial, target
            if target == phi1:
                return trial
        else:
            step *= 0.5
            if abs(step) < abs(phi1 - phi0) * 0.5**max_halvings:
                return trial
