"""The operating-point map's tables computed from the full model (:mod:`.opmap` describes the map).

The contact tables solve the steady-state contact (:mod:`..contact.wave_contact`) on every node of the
fine and coarse grids, by continuation over amplitude, standing-wave ratio and speed ratio, in parallel
worker processes; the linear tables evaluate the stator (Table 5.1's drive-level dependence) and rotor on
the (voltage, temperature) grid. :func:`.opmap.load_or_build` calls this module only when a table is not
in the cache.
"""

import multiprocessing
import os
from concurrent.futures import ProcessPoolExecutor

import numpy as np

from ..contact import wave_contact
from ..contact.interface import Interface
from ..drive import Drive
from ..steady_state import ideal as steady_state
from ..steady_state import ideal_solver
from ..structure.motor import build_motor
from ..structure.presets import load_preset
from .opmap import DEFAULT_SPEC, N_OUT


def temperature_coordinate(polymer, temperature):
    """x(T) = (T - 293.15 K)/20 K - log10 a_T(T)/2: the map's temperature axis (module docstring); increasing.

    Parameters
    ----------
    polymer : materials.ViscoelasticPolymer
    temperature : float or array_like
        [K]
    """
    t = np.asarray(temperature, float)
    log_shift = np.vectorize(polymer.log_shift)(t)
    return (t - 293.15) / 20.0 - 0.5 * log_shift


def temperature_table(polymer, lo=250.15, hi=450.15, step=0.5):
    """(T [K], x(T)) at ``step`` K from ``lo`` — on every measured shift temperature (x.15 K, 2.5 K apart)."""
    t = np.arange(lo, hi + step / 2, step)
    return np.array([t, temperature_coordinate(polymer, t)])


def _degenerate(motor):
    return np.full(2, motor.stator.lam.mean()), np.full(2, motor.rotor.lam.mean())


def _amplitude_max(motor):
    """Amplitude range of the map: 1.5 × the no-load forward amplitude at 200 V_p at the lowest frequency a
    driver would run this rotor at (its lowest stable frequency, else 2 % above the stator resonance) [m kg^½].

    Swept down from the top of the band (the way a driver starts), each point warm-started from the last,
    so the steady states stay on the branch a driver reaches.
    """
    f_res = float(np.sqrt(motor.stator.lam.real.mean()) / (2.0 * np.pi))
    f_floor = motor.lowest_stable_hz or 1.02 * f_res
    best, warm = 0.0, None
    for f in np.linspace(motor.drive_band[1], f_floor, 30):
        op = steady_state.operating_point(motor, Drive.symmetric(200.0, f), 0.0, warm=warm,
                                          eigenvalues=_degenerate(motor), fallback=warm is None)
        if not op.converged:
            break
        warm = op
        best = max(best, float(np.abs(op.stator_modal).max()))
    if best == 0.0:
        raise RuntimeError(f"no no-load solution of {motor.name} in its band {motor.drive_band}")
    return 1.5 * best


def _sweep_order(s_grid):
    """Indices of s from the node nearest 1 upward, then downward (continuation in speed)."""
    start = int(np.argmin(np.abs(np.asarray(s_grid) - 1.0)))
    return start, list(range(start, len(s_grid))) + list(range(start - 1, -1, -1))


def _record(wc):
    return (wc.k_forward.real, wc.k_forward.imag, wc.k_backward.real, wc.k_backward.imag, wc.torque,
            wc.r_forward.real, wc.r_forward.imag, wc.r_backward.real, wc.r_backward.imag, wc.height,
            wc.loss_normal, wc.loss_shear, wc.loss_friction, wc.loss_rotor, wc.contact_fraction,
            wc.stick_fraction, float(wc.converged))


def _motor_at(preset, rotor, temperature):
    return build_motor(preset, rotor=rotor, temperature=temperature, polymer_temperature=temperature, ideal=True)


def _fine_slice(args):
    """Fine-table values for one (frequency, temperature): continuation over A and s, pure wave."""
    preset, rotor, spec, frequency, temperature, amplitudes = args
    motor = _motor_at(preset, rotor, temperature)
    drive = Drive.symmetric(150.0, frequency)
    prob, _, _ = steady_state.ideal_problem(motor, drive, eigenvalues=_degenerate(motor), n_steps=spec.n_steps)
    kin = prob.kinematics
    crest = abs(ideal_solver.crest_speed(prob.surface, prob.omega, 1.0))
    start, order = _sweep_order(spec.speed_ratio)
    out = np.zeros((len(amplitudes), len(spec.speed_ratio), N_OUT))
    anchor = None
    for ia, amp in enumerate(amplitudes):
        y = None if anchor is None else anchor * np.array([amp / amplitudes[ia - 1]] * 2 + [1.0])
        first = y
        for k in order:
            if k == start - 1:
                y = first
            wc = wave_contact.solve_ideal(prob, kin, amp, -spec.speed_ratio[k] * crest * amp, y)
            if not wc.converged:
                wc = wave_contact.solve_ideal(prob, kin, amp, -spec.speed_ratio[k] * crest * amp)
            out[ia, k] = _record(wc)
            y = wc.state
            if k == start:
                first = anchor = y
    return out


def _coarse_slice(args):
    """Coarse-table values for one (frequency, temperature): continuation over A, ρ and s (non-ideal AFT)."""
    preset, rotor, spec, frequency, temperature, amplitudes = args
    motor = _motor_at(preset, rotor, temperature)
    omega = 2.0 * np.pi * frequency
    surface = steady_state.contact_surface(motor)
    iface = Interface(*motor.contact.springs(omega, temperature), mu=motor.contact.mu)
    prob = wave_contact.problem(surface, iface, _degenerate(motor)[1], omega, motor.contact.preload, spec.wave)
    crest = abs(ideal_solver.crest_speed(surface, omega, 1.0))
    s_grid = spec.coarse_speed_ratio
    start, order = _sweep_order(s_grid)
    out = np.zeros((len(amplitudes), len(spec.rho), len(s_grid), N_OUT))
    anchors = {}
    for ia, amp in enumerate(amplitudes):
        for ir, rho in enumerate(spec.rho):
            x = anchors.get(ir)
            if x is not None:
                x = x.copy()
                x[4:8] *= amp / amplitudes[ia - 1]
            first = x
            for k in order:
                if k == start - 1:
                    x = first
                speed = -s_grid[k] * crest * amp
                wc = wave_contact.solve(prob, amp, rho, speed, x0=x)
                if not wc.converged:
                    wc = wave_contact.solve(prob, amp, rho, speed)
                out[ia, ir, k] = _record(wc)
                x = wc.state
                if k == start:
                    first = anchors[ir] = x
    return out


def _run(func, tasks, workers, progress, done, total):
    """Map ``func`` over ``tasks`` in ``workers`` processes, in order, reporting progress.

    Workers are spawned, not forked: a fork would copy the caller's threads' locks (a ROS node's executor)
    and its open files, among them the cache lock, which an orphaned worker would then hold forever.
    """
    results = []
    if workers > 1:
        with ProcessPoolExecutor(workers, mp_context=multiprocessing.get_context("spawn")) as pool:
            for res in pool.map(func, tasks):
                results.append(res)
                done += 1
                if progress:
                    progress(done, total)
    else:
        for task in tasks:
            results.append(func(task))
            done += 1
            if progress:
                progress(done, total)
    return results, done


def build_contact(preset, rotor=None, spec=DEFAULT_SPEC, workers=None, progress=None):
    """The contact tables of a preset's motor (see module docstring); they do not depend on ``ideal``.

    Returns
    -------
    dict
        Axes, ``fine``, ``coarse`` and ``constants`` of an :class:`OperatingMap`.
    """
    p = load_preset(preset, rotor)
    rotor = p.rotor.key
    ref = build_motor(preset, rotor=rotor, ideal=True)
    a_max = _amplitude_max(ref)
    f_res = float(np.sqrt(ref.stator.lam.real.mean()) / (2.0 * np.pi))
    f_lo, f_hi = max(ref.drive_band[0], 0.98 * f_res), ref.drive_band[1]
    frequency = np.linspace(f_lo, f_hi, spec.frequency_points)
    x_table = temperature_table(ref.contact.polymer)
    x_range = np.interp(spec.temperature_range, *x_table)
    temperature_x_ = np.linspace(*x_range, spec.temperature_points)
    temperature = np.interp(temperature_x_, x_table[1], x_table[0])
    amplitudes = a_max * np.geomspace(1.0 / spec.amplitude_span, 1.0, spec.amplitude_points)
    c_frequency = np.linspace(f_lo, f_hi, spec.coarse_frequency_points)
    c_temperature_x = np.linspace(*x_range, spec.coarse_temperature_points)
    c_temperature = np.interp(c_temperature_x, x_table[1], x_table[0])
    c_amplitudes = a_max * np.geomspace(1.0 / spec.amplitude_span, 1.0, spec.coarse_amplitude_points)
    fine_tasks = [(preset, rotor, spec, f, t, tuple(amplitudes)) for f in frequency for t in temperature]
    coarse_tasks = [(preset, rotor, spec, f, t, tuple(c_amplitudes)) for f in c_frequency for t in c_temperature]
    total = len(fine_tasks) + len(coarse_tasks)
    workers = max(1, min(workers or os.cpu_count() or 1, total))
    # the coarse slices are the slow ones: start them first so the pool stays busy
    coarse_res, done = _run(_coarse_slice, coarse_tasks, workers, progress, 0, total)
    fine_res, _ = _run(_fine_slice, fine_tasks, workers, progress, done, total)
    surface = steady_state.contact_surface(ref)
    rm = surface.mean_radius
    constants = {
        "n_waves": ref.n_waves, "faces": surface.faces, "mu": ref.contact.mu, "preload": ref.contact.preload,
        "friction_torque": ideal_solver.friction_torque(surface, ref.contact.mu, ref.contact.preload),
        "crest_factor": float(np.interp(rm, surface.r, surface.vt_s)) / rm,
        "w_s_mean": float(np.interp(rm, surface.r, surface.w_s)),
        "w_r_mean": float(np.interp(rm, surface.r, surface.w_r)), "mean_radius": rm,
        "rotor_inertia": ref.rotor_inertia, "amplitude_max": a_max, "drive_band": list(ref.drive_band),
        "lowest_stable_hz": ref.lowest_stable_hz, "two_sided": bool(ref.two_sided),
    }
    return {
        "frequency": frequency, "temperature": temperature, "temperature_x": temperature_x_, "amplitude": amplitudes,
        "speed_ratio": np.asarray(spec.speed_ratio, float),
        "fine": np.array(fine_res).reshape(frequency.size, temperature.size, amplitudes.size,
                                           len(spec.speed_ratio), N_OUT),
        "coarse_frequency": c_frequency, "coarse_temperature": c_temperature, "coarse_temperature_x": c_temperature_x,
        "coarse_amplitude": c_amplitudes, "x_table": x_table,
        "rho": np.asarray(spec.rho, float), "coarse_speed_ratio": np.asarray(spec.coarse_speed_ratio, float),
        "coarse": np.array(coarse_res).reshape(c_frequency.size, c_temperature.size, c_amplitudes.size,
                                               len(spec.rho), len(spec.coarse_speed_ratio), N_OUT),
        "constants": constants,
    }


def build_linear(preset, rotor, ideal, voltage, temperature):
    """Linear stator tables on the (voltage, stator temperature) grid, and the rotor eigenvalues."""
    tables = {k: [] for k in ("lam_s", "theta", "cp", "theta_sensor", "c_sensor")}
    lam_r = []
    for v in voltage:
        for t in temperature:
            m = build_motor(preset, rotor=rotor, drive_voltage=v, temperature=t, ideal=ideal)
            tables["lam_s"].append(m.stator.lam)
            tables["theta"].append(m.stator.theta)
            tables["cp"].append(m.stator.cp)
            if m.stator.theta_sensor is not None:
                tables["theta_sensor"].append(m.stator.theta_sensor)
                tables["c_sensor"].append(m.stator.c_sensor)
            if v == voltage[0]:
                lam_r.append(m.rotor.lam)
    shape = (len(voltage), len(temperature))
    sensor = bool(tables["theta_sensor"])
    return {
        "voltage": np.asarray(voltage, float), "lam_s": np.array(tables["lam_s"]).reshape(*shape, 2),
        "theta": np.array(tables["theta"]).reshape(*shape, 2, 2), "cp": np.array(tables["cp"]).reshape(*shape, 2),
        "theta_sensor": np.array(tables["theta_sensor"]).reshape(*shape, 2) if sensor else None,
        "c_sensor": np.array(tables["c_sensor"]).reshape(shape) if sensor else None, "lam_r": np.array(lam_r),
    }
