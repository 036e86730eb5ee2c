"""Error of an operating-point map against the full model it was built from, on held-out points.

Held-out points sit midway between the map's nodes in frequency, the temperature coordinate x(T) and ln A
(and, for every third point, between the first two standing-wave ratios of the coarse table). At each, the
full model (:mod:`.wave_contact`, the same equations the map was built from) is solved directly and compared
with the interpolated map:

* torque error at fixed speed ratio s, over s in [0.5, 1.3] (the motoring range), as a fraction of the
  rated torque;
* operating-curve error: the distance of the map's torque-speed points (at the same s) from the full model's
  torque-speed curve in the plane (speed / rated speed, torque / rated torque). Near no-load the curve is
  nearly vertical (the torque swings by several rated torques within a few per cent of speed), so a small
  speed offset is a large torque error at fixed speed; at a given load the motor runs where the curve is,
  and this distance is the error of that operating point;
* no-load speed error (the root of τ(s) = 0 in [0.05, 3]), as a fraction of the rated speed.

Rated values are the model's own: rated torque = half the friction-limited torque μ f r, rated speed = the
no-load speed at 150 V_p, 4 % above the stator resonance. ``bench/opmap_error.py`` prints the figures.
"""

import numpy as np
from scipy.optimize import brentq

from ..physics.contact import wave_contact
from ..physics.contact.interface import Interface
from ..physics.drive import Drive
from ..physics.realtime import opmap
from ..physics.steady_state import ideal as steady_state
from ..physics.steady_state import ideal_solver
from ..physics.structure.motor import build_motor

#: Speed ratios of the torque comparison, the full model's dense curve, and the bracket of the no-load root.
S_VALUES = np.linspace(0.5, 1.3, 9)
S_CURVE = np.linspace(0.3, 1.6, 53)
ROOT_BRACKET = (0.05, 3.0)


def direct(preset, rotor, f, temp, amp, rho, s_values=S_VALUES):
    """Full-model torque [N m] at the speed ratios ``s_values`` and the no-load speed ratio (NaN if none in
    :data:`ROOT_BRACKET`), at drive frequency f [Hz], rotor/polymer temperature [K], forward amplitude [m kg^½]
    and standing-wave ratio rho."""
    motor = build_motor(preset, rotor=rotor, temperature=temp, polymer_temperature=temp, ideal=True)
    eig = (np.full(2, motor.stator.lam.mean()), np.full(2, motor.rotor.lam.mean()))
    prob, _, _ = steady_state.ideal_problem(motor, Drive.symmetric(150.0, f), eigenvalues=eig)
    crest = abs(ideal_solver.crest_speed(prob.surface, prob.omega, 1.0)) * amp
    if rho == 0.0:
        def torque(s, y0=None):
            wc = wave_contact.solve_ideal(prob, prob.kinematics, amp, -s * crest, y0)
            return wc.torque
    else:
        iface = Interface(*motor.contact.springs(prob.omega, temp), mu=motor.contact.mu)
        wprob = wave_contact.problem(prob.surface, iface, eig[1], prob.omega, prob.preload,
                                     opmap.MapSpec().wave)

        def torque(s, y0=None):
            return wave_contact.solve(wprob, amp, rho, -s * crest).torque
    values = np.array([torque(s) for s in s_values])
    try:
        root = brentq(torque, *ROOT_BRACKET, xtol=1e-4)
    except ValueError:
        root = np.nan
    return values, root


def evaluate(preset, rotor, n_points, rng, standing=True):
    """Errors at ``n_points`` held-out points drawn with ``rng`` (every third with a standing part when
    ``standing``).

    Returns
    -------
    rows : list of (f [Hz], T [K], A [m kg^½], rho, torque error, curve error, no-load speed error) — errors
        as fractions of the rated values (speed error NaN where either model has no no-load root in the
        bracket)
    rated_torque, rated_speed : float
        [N m], [rad/s]
    """
    m = opmap.load_or_build(preset, rotor)
    c = m.constants
    rated_torque = 0.5 * c["friction_torque"]
    motor = build_motor(preset, rotor=rotor, ideal=True)
    f_res = float(np.sqrt(motor.stator.lam.real.mean()) / (2 * np.pi))
    rated = steady_state.operating_point(motor, Drive.symmetric(150.0, 1.04 * f_res), 0.0)
    rated_speed = abs(rated.speed)
    rows = []
    for k in range(n_points):
        i_f = rng.integers(0, m.frequency.size - 1)
        i_t = rng.integers(0, m.temperature.size - 1)
        i_a = rng.integers(m.amplitude.size // 3, m.amplitude.size - 1)  # the amplitudes motors run at
        f = 0.5 * (m.frequency[i_f] + m.frequency[i_f + 1])
        temp = float(np.interp(0.5 * (m.temperature_x[i_t] + m.temperature_x[i_t + 1]), m.x_table[1], m.x_table[0]))
        amp = float(np.sqrt(m.amplitude[i_a] * m.amplitude[i_a + 1]))
        rho = float(0.5 * (m.rho[1] + m.rho[2])) if standing and k % 3 == 0 else 0.0
        curve, root = direct(preset, rotor, f, temp, amp, rho, S_CURVE)
        values = curve[[int(np.argmin(abs(S_CURVE - s))) for s in S_VALUES]]
        mapped = np.array([m.lookup(f, temp, amp, rho, s)[0][opmap.TORQUE] for s in S_VALUES])
        try:
            map_root = brentq(lambda s: m.lookup(f, temp, amp, rho, s)[0][opmap.TORQUE], *ROOT_BRACKET, xtol=1e-5)
        except ValueError:
            map_root = np.nan
        crest = m.crest_speed(amp, f)
        torque_err = float(np.max(np.abs(mapped - values)) / rated_torque)
        scale = np.array([crest / rated_speed, 1.0 / rated_torque])
        curve_err = max(_distance_to_polyline(np.array([s, t]) * scale, np.column_stack([S_CURVE, curve]) * scale)
                        for s, t in zip(S_VALUES, mapped, strict=True))
        speed_err = float(abs(map_root - root) * crest / rated_speed) if np.isfinite(root * map_root) else np.nan
        rows.append((f, temp, amp, rho, torque_err, curve_err, speed_err))
    return rows, rated_torque, rated_speed


def _distance_to_polyline(p, vertices):
    """Euclidean distance from point p (2,) to the polyline through ``vertices`` (n, 2)."""
    a, b = vertices[:-1], vertices[1:]
    ab = b - a
    u = np.clip(np.einsum("ij,ij->i", p - a, ab) / np.einsum("ij,ij->i", ab, ab), 0.0, 1.0)
    return float(np.min(np.hypot(*(a + u[:, None] * ab - p).T)))


