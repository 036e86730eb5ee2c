"""Operating-point map: the contact response tabulated from the full model, for real-time stepping.

Each physics step of the transient model needs the steady-state contact response (modal contact forces on
the stator, torque, rotor response, losses) for the present stator wave, rotor speed, drive frequency and
temperature. Solving it takes milliseconds, so it is computed once per motor preset from the full model
(:mod:`.wave_contact`: the contact AFT with the rotor and its height in equilibrium) and interpolated
(numba) at run time. Coordinates:

* drive frequency f [Hz] and rotor/polymer temperature T [K], the latter through the coordinate
  x(T) = (T - 20 °C)/20 K - log10 a_T(T)/2 (:func:`temperature_coordinate`), on whose uniform grid the nodes
  crowd where the polymer's shift factor a_T (3.3.3) moves fastest: its moduli fall fivefold from 20 to
  40 °C and are piecewise power laws in a_T, so the response is smooth in x but not in T,
* forward amplitude A = |a₊| [m kg^½] of the dominant stator wave, as u = ln A,
* standing-wave ratio ρ = |a₋|/|a₊| ∈ [0, 1],
* speed ratio s = Ω/Ω_c(A, f), Ω_c the speed matching the crest velocity of the dominant wave (s ≈ 1 at no
  load; beyond the grid ends the contact slips fully and the response saturates).

Two tables: a **fine** one of the pure traveling wave (ρ = 0) on f, T, u, s — cubic along f, T and u, to
which the envelope's fixed point is sensitive — from the one-trajectory-per-radius kinematics (5.1.3); and
a **coarse** one on f, T, u, ρ, s from the non-ideal AFT, which adds the effect of a standing component
(its value minus its own ρ = 0 value) and alone supplies the backward-wave response k₋, r₋. The linear
stator data that depend on drive level (Table 5.1) and temperature — eigenvalues, Θ̃, C_p, sensor coupling
— are tabulated on a (voltage, temperature) grid. Maps are cached on disk, keyed by the preset file's
content, the rotor, the grids and :data:`MAP_VERSION`, and rebuilt when any of them changes. This module holds
the map, its lookup and its cache; :mod:`.opmap_build` computes the tables from the full model (imported only
to build one).
"""

import hashlib
import json
from dataclasses import asdict, dataclass, field

import numpy as np

from ..contact.nonideal_wave import WaveGrid
from ..jit import jit
from ..structure.presets import load_preset, preset_mapping
from .map_cache import cache_dir, cached

#: Bump when the map's content or meaning changes, to invalidate cached maps.
MAP_VERSION = 5

# Output channels of the map.
(K_PLUS_RE, K_PLUS_IM, K_MINUS_RE, K_MINUS_IM, TORQUE, R_PLUS_RE, R_PLUS_IM, R_MINUS_RE, R_MINUS_IM, HEIGHT,
 LOSS_NORMAL, LOSS_SHEAR, LOSS_FRICTION, LOSS_ROTOR, CONTACT, STICK, CONVERGED) = range(17)
N_OUT = 17
CHANNELS = ("k_plus_re", "k_plus_im", "k_minus_re", "k_minus_im", "torque", "r_plus_re", "r_plus_im",
            "r_minus_re", "r_minus_im", "height", "loss_normal", "loss_shear", "loss_friction", "loss_rotor",
            "contact", "stick", "converged")
#: Channels of the backward wave: the coarse table alone has them.
BACKWARD = (K_MINUS_RE, K_MINUS_IM, R_MINUS_RE, R_MINUS_IM)


@dataclass(frozen=True)
class MapSpec:
    """Grids of an operating-point map.

    Attributes
    ----------
    frequency_points : int
        Fine-table drive frequencies, uniform from just below the stator resonance (0.98 f_ideal, or the
        band's low end if higher) to the band's top.
    temperature_range : tuple of float
        Rotor/polymer temperatures [K] of both tables, end points.
    temperature_points : int
        Fine-table temperatures, uniform in the coordinate x(T) of :func:`temperature_coordinate`.
    amplitude_points, amplitude_span : int, float
        Forward amplitudes, log-uniform from A_max / span to A_max (A_max from :func:`_amplitude_max`).
    speed_ratio : tuple of float
        Speed ratios, dense where the contact goes from slip to stick and back.
    coarse_frequency_points, coarse_temperature_points, coarse_amplitude_points : int
        Axes of the coarse (standing-wave) table.
    rho : tuple of float
        Standing-wave ratios of the coarse table (0 first).
    coarse_speed_ratio : tuple of float
    voltage : tuple of float
        Drive amplitudes [V peak] of the linear stator tables.
    wave : WaveGrid
        Non-ideal contact discretisation of the coarse table (fundamental; points per wavelength; steps).
    n_steps : int
        Time steps per period of the fine table's contact march.
    """

    frequency_points: int = 12
    temperature_range: tuple = (293.15, 373.15)
    temperature_points: int = 12
    amplitude_points: int = 36
    amplitude_span: float = 300.0
    speed_ratio: tuple = (-1.0, -0.3, 0.0, 0.25, 0.45, 0.6, 0.7, 0.78, 0.85, 0.9, 0.94, 0.97, 1.0, 1.03, 1.06, 1.1,
                          1.15, 1.2, 1.27, 1.35, 1.5, 1.75, 2.2, 3.0)
    coarse_frequency_points: int = 4
    coarse_temperature_points: int = 3
    coarse_amplitude_points: int = 12
    rho: tuple = (0.0, 0.15, 0.3, 0.45, 0.6, 0.8, 1.0)
    coarse_speed_ratio: tuple = (-1.0, 0.0, 0.3, 0.5, 0.65, 0.8, 0.9, 0.97, 1.03, 1.1, 1.2, 1.35, 1.6, 2.2, 3.0)
    voltage: tuple = (50.0, 100.0, 150.0, 175.0, 200.0, 250.0)
    wave: WaveGrid = field(default_factory=lambda: WaveGrid((1,), 24, 250))
    n_steps: int = 250


#: The grids of the maps the nodes and the engine use.
DEFAULT_SPEC = MapSpec()


@dataclass(frozen=True)
class OperatingMap:
    """A built map (see module docstring). Arrays are plain numpy for saving and for the numba kernel.

    Attributes
    ----------
    key : str
        Cache key (content hash).
    preset, rotor : str
    ideal : bool
        Linear tables with degenerate, aligned modes (True) or the preset's split and rotation (False).
    frequency, temperature, amplitude, speed_ratio : ndarray
        Fine-table axes [Hz, K, m kg^½, -]; the temperatures are uniform in x(T).
    temperature_x, coarse_temperature_x : ndarray
        The fine and coarse temperature axes in the coordinate x (uniform: the interpolation axes).
    x_table : ndarray, shape (2, n)
        Temperatures [K] (0.5 K apart, at every kink of the measured shift factors) and their x, for the
        kernel's conversion (exact: x is piecewise linear there, smooth elsewhere).
    fine : ndarray, shape (n_f, n_T, n_A, n_s, N_OUT)
        Pure traveling wave (backward channels NaN).
    coarse_frequency, coarse_temperature, coarse_amplitude, rho, coarse_speed_ratio : ndarray
        Coarse-table axes.
    coarse : ndarray, shape (n_f, n_T, n_A, n_rho, n_s, N_OUT)
    voltage : ndarray
        Voltage axis of the linear tables [V].
    lam_s : ndarray, shape (n_V, n_T, 2), complex
        Stator eigenvalues (5.10) at each drive level and stator temperature (fine T axis) [rad^2/s^2].
    theta : ndarray, shape (n_V, n_T, 2, 2), complex
        Θ̃ [N/V kg^-½].
    cp : ndarray, shape (n_V, n_T, 2), complex
        Array capacitances [F].
    theta_sensor : ndarray, shape (n_V, n_T, 2), complex, or None
    c_sensor : ndarray, shape (n_V, n_T), complex, or None
    lam_r : ndarray, shape (n_T, 2), complex
        Rotor eigenvalues [rad^2/s^2].
    constants : dict
        Scalars: n_waves, faces, mu, preload [N], friction_torque [N m], crest_factor Vt(r_m)/r_m
        [kg^-½ m^-1], w_s_mean and w_r_mean [kg^-½], mean_radius [m], rotor_inertia [kg m^2],
        amplitude_max, drive band, lowest stable frequency, two_sided.
    """

    key: str
    preset: str
    rotor: str
    ideal: bool
    frequency: np.ndarray
    temperature: np.ndarray
    temperature_x: np.ndarray
    amplitude: np.ndarray
    speed_ratio: np.ndarray
    fine: np.ndarray
    coarse_frequency: np.ndarray
    coarse_temperature: np.ndarray
    coarse_temperature_x: np.ndarray
    coarse_amplitude: np.ndarray
    rho: np.ndarray
    coarse_speed_ratio: np.ndarray
    coarse: np.ndarray
    voltage: np.ndarray
    lam_s: np.ndarray
    theta: np.ndarray
    cp: np.ndarray
    theta_sensor: np.ndarray
    c_sensor: np.ndarray
    lam_r: np.ndarray
    x_table: np.ndarray
    constants: dict

    def crest_speed(self, amplitude, frequency):
        """|Ω_c| of a dominant wave of modal amplitude ``amplitude`` [m kg^½] at ``frequency`` [Hz] [rad/s]."""
        return 2.0 * np.pi * frequency * self.constants["crest_factor"] * amplitude

    def kernel_arrays(self):
        """The arrays :func:`lookup_kernel` takes, contiguous, with ln A axes."""
        c = np.ascontiguousarray
        return (c(self.fine), c(self.frequency), c(self.temperature_x), c(np.log(self.amplitude)),
                c(self.speed_ratio), c(self.coarse), c(self.coarse_frequency), c(self.coarse_temperature_x),
                c(np.log(self.coarse_amplitude)), c(self.rho), c(self.coarse_speed_ratio), c(self.x_table[0]),
                c(self.x_table[1]))

    def lookup(self, frequency, temperature, amplitude, rho, speed_ratio):
        """Interpolated channels (N_OUT,) and their derivatives along ln A, ρ and s, shape (3, N_OUT)."""
        out = np.empty(N_OUT)
        grads = np.empty((3, N_OUT))
        lookup_kernel(*self.kernel_arrays(), float(frequency), float(temperature), float(np.log(amplitude)),
                      float(rho), float(speed_ratio), ALL_CHANNELS, out, grads, NO_CACHE)
        return out, grads


ALL_CHANNELS = np.arange(N_OUT)


@jit
def _bracket(grid, x):
    """Index i and weight t of x in grid[i]..grid[i+1], clamped to the ends."""
    n = grid.size
    if n == 1 or not x > grid[0]:  # also NaN: clamp low
        return 0, 0.0
    if x >= grid[n - 1]:
        return n - 2, 1.0
    i = np.searchsorted(grid, x) - 1
    return i, (x - grid[i]) / (grid[i + 1] - grid[i])


@jit
def _axis(grid, x, cubic, idx, w, dw):
    """Nodes (idx), weights (w) and d/dx of the weights (dw) of x on one axis; returns the node count.

    Linear, or Catmull-Rom on a uniform axis (ends mirrored linearly). Clamped outside the grid, where the
    derivative is zero.
    """
    n = grid.size
    if n == 1:
        idx[0], w[0], dw[0] = 0, 1.0, 0.0
        return 1
    i, t = _bracket(grid, x)
    h = grid[i + 1] - grid[i]
    inside = grid[0] < x < grid[n - 1]
    if not cubic or n < 3:
        idx[0], idx[1] = i, i + 1
        w[0], w[1] = 1.0 - t, t
        d = 1.0 / h if inside else 0.0
        dw[0], dw[1] = -d, d
        return 2
    t2, t3 = t * t, t * t * t
    c = (0.5 * (-t3 + 2 * t2 - t), 0.5 * (3 * t3 - 5 * t2 + 2), 0.5 * (-3 * t3 + 4 * t2 + t), 0.5 * (t3 - t2))
    dc = (0.5 * (-3 * t2 + 4 * t - 1), 0.5 * (9 * t2 - 10 * t), 0.5 * (-9 * t2 + 8 * t + 1), 0.5 * (3 * t2 - 2 * t))
    for k in range(4):
        w[k], dw[k] = c[k], dc[k]
    if i == 0:  # f(-1) = 2 f(0) - f(1)
        w[1], w[2], dw[1], dw[2] = w[1] + 2 * w[0], w[2] - w[0], dw[1] + 2 * dw[0], dw[2] - dw[0]
        w[0] = dw[0] = 0.0
    if i + 2 > n - 1:  # f(n) = 2 f(n-1) - f(n-2)
        w[2], w[1], dw[2], dw[1] = w[2] + 2 * w[3], w[1] - w[3], dw[2] + 2 * dw[3], dw[1] - dw[3]
        w[3] = dw[3] = 0.0
    for k in range(4):
        idx[k] = min(max(i - 1 + k, 0), n - 1)
        dw[k] = dw[k] / h if inside else 0.0
    return 4


@jit
def _offsets(values, idx, m):
    """Turn the node indices of each axis into flat offsets of their channel records (C order)."""
    stride = values.shape[5]
    for k in range(4, -1, -1):
        for a in range(m[k]):
            idx[k, a] *= stride
        stride *= values.shape[k]


@jit
def _contract(flat, idx, w, m, o, c):
    """Value of channel offset ``c`` at the node of flat offset ``o`` (last three axes), contracted over the
    first two axes (f, x) with their weights ``w[0]``, ``w[1]``; nodes of zero weight are skipped."""
    acc = 0.0
    for a0 in range(m[0]):
        w0 = w[0, a0]
        if w0 == 0.0:
            continue
        for a1 in range(m[1]):
            w1 = w[1, a1]
            if w1 != 0.0:
                acc += w0 * w1 * flat[idx[0, a0] + idx[1, a1] + o + c]
    return acc


@jit
def _accumulate(flat, idx, w, dw, m, channels, alt, w_alt, dw_alt, out, grads, cache, cached):
    """Sum the tensor-product weights (w, d/dx dw) of the nodes (flat offsets idx, counts m) times the
    channel values into ``out[c]`` and ``grads[k, c]`` (k: axes u, ρ, s). Channels with ``alt[i]`` take the
    ρ-axis weights ``w_alt``/``dw_alt`` instead of ``w[3]``/``dw[3]``.

    Values are first contracted over (f, x) per node of the last three axes. With a non-empty ``cached``
    (per such node and channel, the generation ``cached[-1]`` it was contracted in; ``cache``: the values)
    each is contracted once, when first asked for, and reused, which is valid while f and x stay the same
    (:func:`lookup_kernel` starts a new generation when they change).
    """
    n_ch = channels.size
    use_cache = cached.size > 0
    generation = cached[-1] if use_cache else 0
    node = np.empty(n_ch)
    for a2 in range(m[2]):
        w2, d2 = w[2, a2], dw[2, a2]
        if w2 == 0.0 and d2 == 0.0:
            continue
        for a3 in range(m[3]):
            w3, d3, v3, e3 = w[3, a3], dw[3, a3], w_alt[a3], dw_alt[a3]
            if w3 == 0.0 and d3 == 0.0 and v3 == 0.0 and e3 == 0.0:
                continue
            for a4 in range(m[4]):
                w4, d4 = w[4, a4], dw[4, a4]
                if w4 == 0.0 and d4 == 0.0:
                    continue
                o = idx[2, a2] + idx[3, a3] + idx[4, a4]
                if use_cache:
                    for ci in range(n_ch):
                        k = o + channels[ci]
                        if cached[k] != generation:
                            cache[k] = _contract(flat, idx, w, m, o, channels[ci])
                            cached[k] = generation
                        node[ci] = cache[k]
                else:
                    for ci in range(n_ch):
                        node[ci] = _contract(flat, idx, w, m, o, channels[ci])
                for ci in range(n_ch):
                    c = channels[ci]
                    r, dr = (v3, e3) if alt[ci] else (w3, d3)
                    v = node[ci]
                    out[c] += w2 * r * w4 * v
                    grads[0, c] += d2 * r * w4 * v
                    grads[1, c] += w2 * dr * w4 * v
                    grads[2, c] += w2 * r * d4 * v


@jit
def _interp5(values, grids0, grids1, grids2, grids3, grids4, cubic, x, channels, out, grads, correction, cache,
             cached):
    """Tensor-product interpolation of ``values[..., c]`` (C-contiguous) for c in ``channels`` at the 5-D
    point x; ``out[c]`` and ``grads[k, c]`` (d/dx_k for the axes u, ρ, s) are *added to*.

    Channels flagged in ``correction`` get the value at x minus the value at ρ = 0 (same f, T, u, s) instead.
    ``cache``/``cached``: see :func:`_accumulate` (empty: none).
    """
    idx = np.zeros((5, 4), np.int64)
    w = np.zeros((5, 4))
    dw = np.zeros((5, 4))
    m = np.empty(5, np.int64)
    m[0] = _axis(grids0, x[0], cubic[0], idx[0], w[0], dw[0])
    m[1] = _axis(grids1, x[1], cubic[1], idx[1], w[1], dw[1])
    m[2] = _axis(grids2, x[2], cubic[2], idx[2], w[2], dw[2])
    m[3] = _axis(grids3, x[3], cubic[3], idx[3], w[3], dw[3])
    m[4] = _axis(grids4, x[4], cubic[4], idx[4], w[4], dw[4])
    w_alt = w[3].copy()
    dw_alt = dw[3].copy()
    if np.any(correction):
        # weights of ρ minus those of ρ = 0 on the union of their nodes (ρ's own first)
        i0 = np.zeros(4, np.int64)
        w0 = np.zeros(4)
        d0 = np.zeros(4)
        n0 = _axis(grids3, 0.0, cubic[3], i0, w0, d0)
        for b in range(n0):
            shared = False
            for a in range(m[3]):
                if idx[3, a] == i0[b]:
                    w_alt[a] -= w0[b]
                    shared = True
            if not shared:
                idx[3, m[3]] = i0[b]
                w[3, m[3]] = dw[3, m[3]] = dw_alt[m[3]] = 0.0
                w_alt[m[3]] = -w0[b]
                m[3] += 1
    _offsets(values, idx, m)
    _accumulate(values.reshape(-1), idx, w, dw, m, channels, correction, w_alt, dw_alt, out, grads,
                cache, cached)


@jit
def new_cache(fine, coarse):
    """An empty :func:`lookup_kernel` cache for these tables: (key (f, x), fine node values, their generations,
    coarse node values, their generations), a value and a generation per channel of each node, a node being
    one of (u, s) [fine] or (u, ρ, s) [coarse]; the last entry of each generation array is the current one."""
    n_fine = fine.shape[2] * fine.shape[3] * fine.shape[4]
    n_coarse = coarse.shape[2] * coarse.shape[3] * coarse.shape[4] * coarse.shape[5]
    return (np.full(2, np.nan), np.empty(n_fine), np.zeros(n_fine + 1, np.int64), np.empty(n_coarse),
            np.zeros(n_coarse + 1, np.int64))


#: No cache: every lookup contracts its nodes afresh.
NO_CACHE = (np.empty(0), np.empty(0), np.zeros(0, np.int64), np.empty(0), np.zeros(0, np.int64))

_FINE_CUBIC = np.array([True, True, True, False, False])
_COARSE_CUBIC = np.array([False, False, True, False, False])
_RHO0 = np.zeros(1)


@jit
def x_of_temperature(t_table, x_table, temperature):
    """The map coordinate x of a temperature [K], from the conversion table (linear; clamped at its ends)."""
    i, w = _bracket(t_table, temperature)
    return (1.0 - w) * x_table[i] + w * x_table[i + 1]


@jit
def lookup_kernel(fine, f_f, f_x, f_u, f_s, coarse, c_f, c_x, c_u, c_rho, c_s, t_table, x_table, f, temp, u, rho, s,
                  channels, out, grads, cache):
    """Map value at (f, T, u = ln A, ρ, s): fine(ρ = 0) + coarse(ρ) - coarse(0), the backward-wave channels
    from the coarse table alone (module docstring); T [K] enters as x(T). ``grads`` (3, N_OUT): d/du, d/dρ,
    d/ds.

    Beyond the speed-ratio ends the response is held (full slip), except the friction loss, which is
    continued linearly in s (it grows with the sliding speed). The loss channels are clipped at 0.

    ``cache``: :data:`NO_CACHE`, or :func:`new_cache` for a series of lookups at mostly the same (f, T) (a
    time step's): it keeps both tables' nodes contracted over (f, x) and starts over when (f, T) changes.
    """
    xt = x_of_temperature(t_table, x_table, temp)
    key, fine_cache, fine_cached, coarse_cache, coarse_cached = cache
    if key.size > 0 and not (key[0] == f and key[1] == xt):
        key[0], key[1] = f, xt
        fine_cached[-1] += 1  # a new generation: every value contracted before is stale
        coarse_cached[-1] += 1
    n_out = out.size
    for c in range(n_out):
        out[c] = 0.0
        grads[0, c] = 0.0
        grads[1, c] = 0.0
        grads[2, c] = 0.0
    fine5 = fine.reshape(fine.shape[0], fine.shape[1], fine.shape[2], 1, fine.shape[3], fine.shape[4])
    forward = np.empty(channels.size, np.int64)
    backward = np.zeros(channels.size, np.bool_)
    n_fw = 0
    for i in range(channels.size):
        c = channels[i]
        backward[i] = c == K_MINUS_RE or c == K_MINUS_IM or c == R_MINUS_RE or c == R_MINUS_IM
        if not backward[i]:
            forward[n_fw] = c
            n_fw += 1
    forward = forward[:n_fw]
    x = np.array([f, xt, u, 0.0, s])
    _interp5(fine5, f_f, f_x, f_u, _RHO0, f_s, _FINE_CUBIC, x, forward, out, grads, np.zeros(n_fw, np.bool_),
             fine_cache, fine_cached)
    # the standing-wave correction of the forward channels and the backward channels, in one pass
    x[3] = rho
    _interp5(coarse, c_f, c_x, c_u, c_rho, c_s, _COARSE_CUBIC, x, channels, out, grads, ~backward, coarse_cache,
             coarse_cached)
    lo, hi = f_s[0], f_s[f_s.size - 1]
    if s < lo or s > hi:
        # friction keeps growing with the sliding speed: continue it with the slope at the end
        edge = lo if s < lo else hi
        inner = f_s[1] if s < lo else f_s[f_s.size - 2]
        near = np.zeros(n_out)
        far = np.zeros(n_out)
        g_tmp = np.zeros((3, n_out))
        one = np.array([LOSS_FRICTION])
        plain = np.zeros(1, np.bool_)
        _interp5(fine5, f_f, f_x, f_u, _RHO0, f_s, _FINE_CUBIC, np.array([f, xt, u, 0.0, edge]), one, near, g_tmp,
                 plain, fine_cache, fine_cached)
        _interp5(fine5, f_f, f_x, f_u, _RHO0, f_s, _FINE_CUBIC, np.array([f, xt, u, 0.0, inner]), one, far, g_tmp,
                 plain, fine_cache, fine_cached)
        for c in channels:
            if c == LOSS_FRICTION:
                slope = (near[c] - far[c]) / (edge - inner)
                out[c] += slope * (s - edge)
    # every loss is >= 0 at every node; the cubic interpolation may dip below where one vanishes (friction at
    # full stick): a loss is never negative
    for c in channels:
        if c == LOSS_NORMAL or c == LOSS_SHEAR or c == LOSS_FRICTION or c == LOSS_ROTOR:
            if out[c] < 0.0:
                out[c] = 0.0
                grads[0, c] = grads[1, c] = grads[2, c] = 0.0


# ----------------------------------------------------------------------------------------------------------
# the cache


def _preset_digest(preset, rotor, ideal, spec):
    p = load_preset(preset, rotor)
    source = json.dumps(preset_mapping(p), sort_keys=True, default=str).encode()
    payload = json.dumps({"spec": asdict(spec), "ideal": ideal, "rotor": p.rotor.key, "version": MAP_VERSION},
                         sort_keys=True, default=str).encode()
    return hashlib.sha256(source + payload).hexdigest()[:20], p


def load_or_build(preset, rotor=None, ideal=False, spec=DEFAULT_SPEC, progress=None, workers=None):
    """The map of this preset and rotor, its tables taken from the cache (:func:`cache_dir`) or built.

    The contact tables (the slow part, independent of ``ideal``) and the linear tables are cached apart,
    keyed by the preset's content, the rotor, the grids and :data:`MAP_VERSION`.
    """
    key, p = _preset_digest(preset, rotor, ideal, spec)
    key_c, _ = _preset_digest(preset, rotor, None, spec)
    stem = f"{p.name}-{p.rotor.key}"
    from . import opmap_build  # the full model's solvers, imported only when a table must be built

    contact = cached(cache_dir() / f"{stem}-contact-{key_c}.npz",
                      lambda: opmap_build.build_contact(preset, p.rotor.key, spec, workers, progress))
    linear = cached(cache_dir() / f"{stem}-linear-{'ideal' if ideal else 'real'}-{key}.npz",
                     lambda: opmap_build.build_linear(preset, p.rotor.key, ideal, spec.voltage, contact["temperature"]))
    linear.setdefault("theta_sensor", None)
    linear.setdefault("c_sensor", None)
    return OperatingMap(key=key, preset=p.name, rotor=p.rotor.key, ideal=ideal, **contact, **linear)
