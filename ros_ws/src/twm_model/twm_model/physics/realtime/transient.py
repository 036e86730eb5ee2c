"""The motor in time: stator wave envelope, rotor speed, shaft angle and temperatures.

State and equations (SI, kelvin):

* Stator wave. The B0,N pair z(t) = Re(Z(t) e^{iφ(t)}), φ̇ = ω, with a slowly varying complex envelope Z
  (relative to phase A's voltage). Dropping Z̈ and ω̇Z from (2.58) gives

      2iω Ż = Θ̃V + F(Z) - (Λ_s - ω²) Z,

  whose fixed point is the harmonic balance (5.17); its decay rate Im λ / 2ω is the modal time constant of
  the complex eigenvalues (milliseconds). The contact force comes from the operating-point map as
  F± = k± a± in the wave basis a± = (Z_c ± iZ_s)/2.
* Rotor: J dΩ/dt = τ_int(A, ρ, Ω) - τ_load(Ω, θ) (2.40) with the rotor's and the load's inertia, the
  interface torque from the map, integrated together with the envelope (the coupling is stiff: dτ_int/dΩ
  gives a sub-millisecond mechanical time constant, and the contact force depends on the speed ratio).
  The rotor's modal states and height are slaved (they settle in microseconds). dθ/dt = Ω.
* Integration: y = (Z, Ω, θ) takes exponential Rosenbrock-Euler steps with the Jacobian of the whole
  right-hand side (φ₁ of the 6x6 step matrix), exact for the linear part and stable for the stiff coupling
  at any step. While the state stays within :data:`JACOBIAN_REUSE` of where J was taken (near a steady
  state) the step keeps φ₁ and takes the map's contact force and torque from their first-order expansion
  about that point (an error of order JACOBIAN_REUSE²). A step is halved until its change of the stored
  mechanical energy matches the trapezoid of its power flows (:data:`ENERGY_TOLERANCE`), so that the 1 ms
  default step follows the ODE, a fixed point's stability included; see :func:`_advance`.
* Energy: every step's power flows (electrical input, stator-side losses, the contact's dissipation, what
  the load takes) are integrated into :class:`Energy`; the contact dissipates what the stator wave and the
  rotor deliver to it (the first law; the map's loss channels only split it), and that heat goes into the
  thermal network. :class:`StoredEnergy` closes the balance.
* Above the map's amplitude range the rotor touches the crests only: the contact's forces stay at their
  values at the edge and its powers grow with the sliding velocities (:func:`_contact`).
* Unpowered (no wave), the rotor is held by static friction up to μ f_preload r (times the faces) — a
  defining feature of these motors, "even higher holding torque is maintained when unpowered" (thesis 1.1.1) —
  and slides with that torque beyond it (Karnopp stick-slip, exact backward Euler: :func:`_coulomb`).
  Without a drive the contact may only take energy from a decaying wave: friction-excited vibration of a
  switched-off stator (a back-driven motor feeding its own wave) is outside the model.
* Temperatures: the three-node network of :mod:`.thermal`, heated by the dissipated energy integrated over
  :data:`THERMAL_PERIOD`; the stator temperature sets Λ_s, Θ̃ and C_p (through the map's linear tables:
  resonance falls with temperature), the rotor temperature the polymer and rotor response (through the map's
  temperature axis).

Voltage harmonics and the contact's higher harmonics are not part of the transient model (the steady-state
non-ideal solver has them); the fundamental of a non-ideal wave is.
"""

import cmath
import math
from dataclasses import dataclass

import numpy as np

from ..jit import jit
from ..steady_state.performance import Losses
from . import opmap
from .opmap import ALL_CHANNELS, lookup_kernel
from .snapshot import MotorSnapshot, Terminals
from .thermal import ThermalNetwork, heat_split

# state vector layout
ZC_RE, ZC_IM, ZS_RE, ZS_IM, SPEED, ANGLE, LOCKED = range(7)
N_STATE = 7
# per-step outputs of the kernel (last step)
(O_TORQUE, O_K_RE, O_K_IM, O_KM_RE, O_KM_IM, O_RP_RE, O_RP_IM, O_RM_RE, O_RM_IM, O_HEIGHT, O_NORMAL, O_SHEAR,
 O_FRICTION, O_ROTOR_LOSS, O_CONTACT, O_STICK, O_CONVERGED, O_DOMINANT, O_RHO, O_SRATIO, O_AMP, O_CLAMPED,
 O_LOAD) = range(23)
N_OUT = 23
# energy ledger of the kernel (accumulated [J]; :func:`_powers` gives the powers)
P_L_ELEC, P_L_STATOR, P_L_CONTACT, P_L_LOAD = range(4)
N_LEDGER = 4

#: Below this fraction of the map's largest amplitude there is no wave to speak of: the motor reports itself
#: unpowered (the rotor meets plain friction already below the map's smallest amplitude).
NO_WAVE = 1e-4
#: Speed scale of the sliding friction's smoothing in the torque output below the map, blended into the map's
#: torque (τ = -τ_f tanh(Ω / FRICTION_SMOOTHING)) [rad/s]; the rotor's dynamics there use Coulomb's friction.
FRICTION_SMOOTHING = 1e-3
#: Largest relative change of the stator wave over one envelope step, and the deepest step halving.
MAX_CHANGE = 0.2
MAX_SPLIT = 256
#: Largest difference between a step's change of the stored mechanical energy and the trapezoid of its power
#: flows, relative to their magnitude, before the step is halved.
ENERGY_TOLERANCE = 1e-3
#: While the state stays this close (relative) to where the Jacobian was taken, the step keeps it and expands
#: the contact about that point instead of a map lookup (:func:`_advance`).
JACOBIAN_REUSE = 1e-3
#: Period of the thermal network's update [s]: the loss heat is integrated over it, and the temperatures the
#: physics sees (Λ_s, Θ̃, C_p; the polymer and rotor through the map) change at its end. The network's time
#: constants are minutes: a warm-up moves the stator by ~4 mK per period.
THERMAL_PERIOD = 0.1


@dataclass
class Load:
    """Shaft load: τ_load = constant + viscous Ω + stiffness (θ - spring_zero) + external (SetLoad.srv).

    Positive torque opposes positive speed. ``inertia`` adds to the rotor's [kg m^2].
    """

    constant: float = 0.0
    viscous: float = 0.0
    stiffness: float = 0.0
    spring_zero: float = 0.0
    external: float = 0.0
    use_external: bool = False
    inertia: float = 0.0

    def __post_init__(self):
        for name in ("constant", "viscous", "stiffness", "spring_zero", "external", "inertia"):
            if not np.isfinite(getattr(self, name)):
                raise ValueError(f"load {name} must be finite")
        if self.viscous < 0 or self.stiffness < 0 or self.inertia < 0:
            raise ValueError("load viscous, stiffness and inertia must be >= 0")


@dataclass
class Energy:
    """Energies [J] the motor has exchanged since it was built (:attr:`MotorSimulator.energy`).

    ``electrical``: drawn at the terminals (5.18); ``load``: delivered to the load's constant, viscous and
    external torque (its spring's is stored); ``dissipated``: heat generated, the stator-side losses (5.21-5.24)
    and ``contact``, what the contact takes from the stator wave and the rotor (>= 0: it is passive);
    ``environment``: heat given off to ambient and cooling air; ``external``: stored energy changed from outside
    (:meth:`MotorSimulator.set_load`, :meth:`MotorSimulator.reset`). With :class:`StoredEnergy` S,
    electrical = load + dissipated + ΔS_mechanical and dissipated = environment + ΔS_thermal, up to the
    integration error (less ``external``).
    """

    electrical: float = 0.0
    load: float = 0.0
    dissipated: float = 0.0
    contact: float = 0.0
    environment: float = 0.0
    external: float = 0.0


@dataclass(frozen=True)
class StoredEnergy:
    """Energy stored in the motor [J]: ``kinetic`` ½ J Ω² (rotor and load inertia), ``spring`` ½ k (θ - θ₀)² of
    the load, ``wave`` ½ ω² |Z|² of the stator envelope (the form its equation conserves), ``thermal``
    Σ C_i T_i of the thermal network [J, from 0 K] with the heat not yet handed to it."""

    kinetic: float
    spring: float
    wave: float
    thermal: float

    @property
    def mechanical(self):
        return self.kinetic + self.spring + self.wave

    @property
    def total(self):
        return self.mechanical + self.thermal


@jit
def _bilinear(table, g_v, g_t, v, t):
    """Bilinear interpolation over the (voltage, temperature) axes of a complex table (clamped)."""
    iv, wv = opmap._bracket(g_v, v)
    it, wt = opmap._bracket(g_t, t)
    jv = min(iv + 1, g_v.size - 1)
    jt = min(it + 1, g_t.size - 1)
    return ((1 - wv) * ((1 - wt) * table[iv, it] + wt * table[iv, jt])
            + wv * ((1 - wt) * table[jv, it] + wt * table[jv, jt]))


@jit
def _electrical(lam_tab, theta_tab, cp_tab, sensor_tab, c_sensor_tab, g_v, g_t, level, temp, z, v, omega, out):
    """Electrical side at the fundamental for the stator envelope ``z`` (2, complex) and phasors ``v`` (2):
    the linear data at drive level ``level`` [V] and stator temperature ``temp`` [K] (bilinear in the map's
    tables; an empty ``sensor_tab``: no sensor electrode), then into ``out`` (9, complex): currents I_A, I_B
    (2.74) [A], sensor voltage (2.61) [V] (NaN without one), input power P_em + P_diel (5.18, 5.21), P_diel,
    the coupling term P_em - ½ Re((iωZ)ᴴ Θ̃ V) = -ω Re(Vᴴ (Im Θ̃)ᵀ Z) (5.23; exactly 0 with the measured
    damping's real Θ̃), the stator damping loss (5.24) [W], λ_c, λ_s.

    The fundamental-only form of :mod:`.performance` (``test_transient`` checks they agree), compiled for the
    time-marching loop.
    """
    lam = _bilinear(lam_tab, g_v, g_t, level, temp)
    theta = _bilinear(theta_tab, g_v, g_t, level, temp)
    cp = _bilinear(cp_tab, g_v, g_t, level, temp)
    iw = 1j * omega
    p_em = 0.0
    p_diel = 0.0
    for k in range(2):
        coupled = z[0] * theta[0, k] + z[1] * theta[1, k]  # (Θ̃ᵀ Z)_k
        out[k] = iw * (coupled + cp[k] * v[k])
        p_em += 0.5 * (np.conj(v[k]) * iw * coupled).real
        p_diel += 0.5 * (np.conj(v[k]) * iw * cp[k] * v[k]).real
    coupling = 0.0
    damping = 0.0
    for j in range(2):
        rate = np.conj(iw * z[j])
        for k in range(2):  # P_em - the coupling work (5.23) = -ω Re(Vᴴ (Im Θ̃)ᵀ Z): 0 for a real Θ̃
            coupling -= omega * (np.conj(v[k]) * theta[j, k].imag * z[j]).real
        damping += 0.5 * (rate * lam[j] * z[j]).real
    out[2] = np.nan
    if sensor_tab.shape[0] > 0:
        sensor = _bilinear(sensor_tab, g_v, g_t, level, temp)
        out[2] = -(z[0] * sensor[0] + z[1] * sensor[1]) / _bilinear(c_sensor_tab, g_v, g_t, level, temp)
    out[3] = p_em + p_diel
    out[4] = p_diel
    out[5] = coupling
    out[6] = damping
    out[7] = lam[0]
    out[8] = lam[1]


_INV_FACTORIAL = 1.0 / np.array([math.factorial(k) for k in range(12)], float)


@jit
def _matmul(a, b, out):
    """out = a @ b for small square matrices (explicit loops: no BLAS call, no allocation)."""
    n = a.shape[0]
    for i in range(n):
        for j in range(n):
            acc = 0.0
            for k in range(n):
                acc += a[i, k] * b[k, j]
            out[i, j] = acc


@jit
def _phi1(a, phi, work):
    """phi = φ₁(a) = Σ_k a^k / (k+1)! (= a⁻¹(e^a - I) for a regular a) of a small real matrix: scaling to
    norm <= 1/4, the degree-10 Taylor polynomial (truncation < 1e-15) by Paterson-Stockmeyer (5 products
    instead of Horner's 9), squaring back by φ₁(2X) = ½ φ₁(X) (e^X + I) with e^X = I + X φ₁(X).
    ``work`` is a (5, n, n) scratch array.
    """
    n = a.shape[0]
    norm = 0.0
    for i in range(n):
        row = 0.0
        for j in range(n):
            row += abs(a[i, j])
        norm = max(norm, row)
    squarings = max(0, int(np.ceil(np.log2(norm / 0.25)))) if norm > 0.25 else 0
    scale = 1.0 / 2.0**squarings
    x, x2, x3, tmp, e = work[0], work[1], work[2], work[3], work[4]
    for i in range(n):
        for j in range(n):
            x[i, j] = a[i, j] * scale
    _matmul(x, x, x2)
    _matmul(x2, x, x3)
    # T(X) = C0 + X3 (C1 + X3 (C2 + X3 C3)), C_k = Σ_j X^j / (3k + j + 1)!, j <= 2 (j <= 1 for C3)
    inv = _INV_FACTORIAL
    for i in range(n):
        for j in range(n):
            phi[i, j] = inv[10] * (1.0 if i == j else 0.0) + inv[11] * x[i, j]
    for block in range(2, -1, -1):
        _matmul(x3, phi, tmp)
        c0, c1, c2 = inv[3 * block + 1], inv[3 * block + 2], inv[3 * block + 3]
        for i in range(n):
            for j in range(n):
                phi[i, j] = tmp[i, j] + c0 * (1.0 if i == j else 0.0) + c1 * x[i, j] + c2 * x2[i, j]
    if squarings == 0:
        return
    _matmul(x, phi, e)
    for i in range(n):
        e[i, i] += 1.0
    for k in range(squarings):
        for i in range(n):
            e[i, i] += 1.0
        _matmul(phi, e, tmp)
        for i in range(n):
            e[i, i] -= 1.0
            for j in range(n):
                phi[i, j] = 0.5 * tmp[i, j]
        if k < squarings - 1:
            _matmul(e, e, tmp)
            e[:, :] = tmp


@jit
def _balance(a, d):
    """Scale the step's Jacobian ``a`` (6x6, y = (Z, Ω, θ)) in place to D⁻¹ a D, D = diag(d) written to
    ``d``: 1 for Z, one power of two g (exact in floating point) for Ω and θ; φ₁(a) = D φ₁(D⁻¹ a D) D⁻¹.

    The state mixes units (Z in m kg^½, Ω in rad/s): unbalanced, the couplings Z → Ω and Ω → Z differ by
    ~1e16 and the norm that :func:`_phi1` scales by is ~1e9 (some thirty squarings more). g is their
    geometric balance, g² ≈ Σ|a[4, :4]| / Σ|a[:4, 4]|.
    """
    r = 0.0
    c = 0.0
    for i in range(4):
        r += abs(a[4, i])
        c += abs(a[i, 4])
    g = 1.0
    if 0.0 < c < np.inf and 0.0 < r < np.inf:
        g = 2.0 ** np.round(0.5 * np.log2(r / c))
    n = a.shape[0]
    for i in range(n):
        d[i] = g if i == 4 or i == 5 else 1.0
    if g == 1.0:
        return
    for i in range(4, 6):
        for k in range(n):
            a[i, k] /= g
            a[k, i] *= g


@jit
def _real(c, out, r, k):
    """Write the real 2x2 representation of multiplication by complex c into out[r:r+2, k:k+2]."""
    out[r, k] = c.real
    out[r, k + 1] = -c.imag
    out[r + 1, k] = c.imag
    out[r + 1, k + 1] = c.real


@jit
def _wave_jacobian(a_major, a_minor, k_major, k_minor, grads, rho, s, crest, sign, jac):
    """Jacobian (5x5 real) of (F_M, F_m, τ) w.r.t. (a_M, a_m, Ω) in the map's forward-dominant frame.

    F_M = k_M a_M and F_m = k_m a_m; k and the map torque τ depend on u = ln|a_M|, ρ = |a_m|/|a_M| and
    s = -sign Ω / (crest_factor ω |a_M|) = -sign Ω / crest. ``grads`` holds d/du, d/dρ, d/ds (rows) of
    (k_M re, k_M im, k_m re, k_m im, τ) (columns).
    """
    big = abs(a_major)
    small = abs(a_minor)
    for i in range(5):
        for j in range(5):
            jac[i, j] = 0.0
    _real(k_major, jac, 0, 0)
    _real(k_minor, jac, 2, 2)
    ds_dspeed = -sign / crest
    for wave in range(2):
        a = a_major if wave == 0 else a_minor
        v = a * (grads[2, 2 * wave] + 1j * grads[2, 2 * wave + 1]) * ds_dspeed
        jac[2 * wave, 4] = v.real
        jac[2 * wave + 1, 4] = v.imag
    jac[4, 4] = grads[2, 4] * ds_dspeed
    if big == 0.0:
        return
    # derivative rows of the scalar coordinates w.r.t. (Re a_M, Im a_M, Re a_m, Im a_m); unit vectors first,
    # so that tiny waves do not underflow
    ux, uy = a_major.real / big / big, a_major.imag / big / big
    du = np.array([ux, uy, 0.0, 0.0])
    drho = np.array([-rho * ux, -rho * uy, 0.0, 0.0])
    if small > 0.0:
        drho[2] = a_minor.real / small / big
        drho[3] = a_minor.imag / small / big
    ds = np.array([-s * ux, -s * uy, 0.0, 0.0])
    for wave in range(2):
        a = a_major if wave == 0 else a_minor
        dk_du = grads[0, 2 * wave] + 1j * grads[0, 2 * wave + 1]
        dk_drho = grads[1, 2 * wave] + 1j * grads[1, 2 * wave + 1]
        dk_ds = grads[2, 2 * wave] + 1j * grads[2, 2 * wave + 1]
        for col in range(4):
            v = a * (dk_du * du[col] + dk_drho * drho[col] + dk_ds * ds[col])
            jac[2 * wave, col] += v.real
            jac[2 * wave + 1, col] += v.imag
    for col in range(4):
        jac[4, col] = grads[0, 4] * du[col] + grads[1, 4] * drho[col] + grads[2, 4] * ds[col]


def _basis():
    """Real 5x5 forms of Z = T a (Z_c = a+ + a-, Z_s = -i a+ + i a-) and a = T⁻¹ Z, Ω passed through."""
    t = np.zeros((5, 5))
    minus_i, plus_i = np.array([[0.0, 1.0], [-1.0, 0.0]]), np.array([[0.0, -1.0], [1.0, 0.0]])
    t[:4, :4] = np.block([[np.eye(2), np.eye(2)], [minus_i, plus_i]])
    t[4, 4] = 1.0
    return t, np.linalg.inv(t)


_T5, _TI5 = _basis()


@jit
def _contact(maps, freq, temp_r, zc, zs, speed, crest_factor, a_min, fric, passive, out, jac, channels, cache):
    """Map lookup for the present wave and speed.

    Fills ``out`` and, when ``jac`` has shape (5, 5), the real Jacobian of the stator's modal contact force
    F = (F_c, F_s) and the interface torque τ (rows) with respect to Z = (Z_c, Z_s) and Ω (columns).
    Returns (k₊, k₋, τ, dτ/dΩ) in the user frame, with F± = k± a± and a± = (Z_c ± iZ_s)/2. ``passive`` (no
    drive): the contact only takes energy from each wave, Im k± <= 0 (module docstring). ``cache``: see
    :func:`opmap.lookup_kernel`.
    """
    n_out = opmap.N_OUT
    res = np.empty(n_out)
    grads = np.empty((3, n_out))
    plus = 0.5 * (zc + 1j * zs)
    minus = 0.5 * (zc - 1j * zs)
    forward = abs(plus) >= abs(minus)
    major = abs(plus) if forward else abs(minus)
    minor = abs(minus) if forward else abs(plus)
    rho = minor / major if major > 0 else 0.0
    amp = max(major, a_min)
    crest = 2.0 * np.pi * freq * crest_factor * amp
    # forward-dominant frame of the map: the forward wave drives toward -θ (s > 0 when motoring)
    sign = 1.0 if forward else -1.0
    s = -sign * speed / crest
    fine, f_f, f_x, f_u, f_s, coarse, c_f, c_x, c_u, c_rho, c_s, t_table, x_table = maps
    lookup_kernel(fine, f_f, f_x, f_u, f_s, coarse, c_f, c_x, c_u, c_rho, c_s, t_table, x_table, freq, temp_r,
                  np.log(amp), rho, s, channels, res, grads, cache)
    torque = sign * res[opmap.TORQUE]
    d_torque = -grads[2, opmap.TORQUE] / crest  # dτ/dΩ = sign · dτ/ds · (-sign / Ω_c)
    k_major = res[opmap.K_PLUS_RE] + 1j * res[opmap.K_PLUS_IM]
    k_minor = res[opmap.K_MINUS_RE] + 1j * res[opmap.K_MINUS_IM]
    clamped = 0.0
    x_r = opmap.x_of_temperature(t_table, x_table, temp_r)
    a_top = np.exp(f_u[f_u.size - 1])
    # above the map the rotor touches the crests only: forces stay at their edge values (the contact force
    # on the stator saturates, F = k a with k ∝ 1/|a|), the sliding velocities grow with the wave, and so
    # does every power of the contact (similarity at fixed speed ratio: energy-consistent with the edge)
    beyond = major / a_top if major > a_top else 1.0
    if beyond > 1.0 or freq < f_f[0] or freq > f_f[f_f.size - 1] or x_r < f_x[0] or x_r > f_x[f_x.size - 1]:
        clamped = 1.0
    k_major /= beyond
    k_minor /= beyond
    # power the contact feeds into a wave: ω Im(k) |a|² (F = k a)
    pump_major = passive and k_major.imag > 0.0
    pump_minor = passive and k_minor.imag > 0.0
    if pump_major:
        k_major = k_major.real + 0j
    if pump_minor:
        k_minor = k_minor.real + 0j
    weight = 1.0
    if major < a_min:  # below the map: blend toward plain sliding friction
        weight = major / a_min
        smooth = FRICTION_SMOOTHING
        torque = weight * torque - (1.0 - weight) * fric * np.tanh(speed / smooth)
        d_torque = weight * d_torque - (1.0 - weight) * fric / smooth / np.cosh(speed / smooth) ** 2
    if jac.shape[0] == 5:
        # map grads for (k_M, k_m, τ), the Jacobian in the wave basis, then in Z = T a
        kg = np.zeros((3, 5))
        if major >= a_min:  # below the map the coefficients are frozen at its edge
            for r in range(3):
                kg[r, 0] = grads[r, opmap.K_PLUS_RE] / beyond
                kg[r, 1] = grads[r, opmap.K_PLUS_IM] / beyond
                kg[r, 2] = grads[r, opmap.K_MINUS_RE] / beyond
                kg[r, 3] = grads[r, opmap.K_MINUS_IM] / beyond
                kg[r, 4] = grads[r, opmap.TORQUE]
            if beyond > 1.0:  # d/du of k ∝ 1/|a| (the map's own d/du is zero beyond its edge)
                kg[0, 0], kg[0, 1] = -k_major.real, -k_major.imag
                kg[0, 2], kg[0, 3] = -k_minor.real, -k_minor.imag
            for r in range(3):
                if pump_major:
                    kg[r, 1] = 0.0
                if pump_minor:
                    kg[r, 3] = 0.0
        a_m = plus if forward else minus
        a_n = minus if forward else plus
        jw = np.empty((5, 5))
        _wave_jacobian(a_m, a_n, k_major, k_minor, kg, rho, s, crest, sign, jw)
        # reorder (major, minor) → (plus, minus); Ω stays last
        ja = np.empty((5, 5))
        order = np.array([0, 1, 2, 3, 4]) if forward else np.array([2, 3, 0, 1, 4])
        for i in range(5):
            for j in range(5):
                ja[order[i], order[j]] = jw[i, j]
        work = np.empty((5, 5))
        jz = np.empty((5, 5))
        _matmul(_T5, ja, work)
        _matmul(work, _TI5, jz)
        for i in range(5):
            for j in range(5):
                jac[i, j] = jz[i, j]
        for j in range(4):  # torque row to the user frame
            jac[4, j] *= sign
        jac[4, 4] = d_torque
    out[O_TORQUE] = torque
    out[O_K_RE] = k_major.real
    out[O_K_IM] = k_major.imag
    out[O_KM_RE] = k_minor.real
    out[O_KM_IM] = k_minor.imag
    out[O_RP_RE] = res[opmap.R_PLUS_RE] / beyond
    out[O_RP_IM] = res[opmap.R_PLUS_IM] / beyond
    out[O_RM_RE] = res[opmap.R_MINUS_RE] / beyond
    out[O_RM_IM] = res[opmap.R_MINUS_IM] / beyond
    out[O_HEIGHT] = res[opmap.HEIGHT]
    w2 = weight * weight * beyond
    out[O_NORMAL] = w2 * res[opmap.LOSS_NORMAL]
    out[O_SHEAR] = w2 * res[opmap.LOSS_SHEAR]
    out[O_FRICTION] = beyond * weight * res[opmap.LOSS_FRICTION] + (1.0 - weight) * fric * abs(speed)
    out[O_ROTOR_LOSS] = w2 * res[opmap.LOSS_ROTOR]
    out[O_CONTACT] = res[opmap.CONTACT]
    out[O_STICK] = res[opmap.STICK]
    out[O_CONVERGED] = res[opmap.CONVERGED]
    out[O_DOMINANT] = sign
    out[O_RHO] = rho
    out[O_SRATIO] = s
    out[O_AMP] = major
    out[O_CLAMPED] = clamped
    if forward:
        return k_major, k_minor, torque, d_torque
    return k_minor, k_major, torque, d_torque


@jit
def _times_c(c, jf, detune, jg, js):
    """J_ZZ = R(c) (J_F + detune) and J_ZΩ = R(c) dF/dΩ, R(c) the real form of multiplying each of the two
    complex rows by c."""
    for k in range(2):
        r, i = 2 * k, 2 * k + 1
        for j in range(5):
            x_re = jf[r, j] + (detune[r, j] if j < 4 else 0.0)
            x_im = jf[i, j] + (detune[i, j] if j < 4 else 0.0)
            y_re = c.real * x_re - c.imag * x_im
            y_im = c.imag * x_re + c.real * x_im
            if j < 4:
                jg[r, j], jg[i, j] = y_re, y_im
            else:
                js[r], js[i] = y_re, y_im


#: Channels the envelope step needs; the rest are looked up once per :meth:`MotorSimulator.step` call.
_WAVE_CHANNELS = np.array([opmap.K_PLUS_RE, opmap.K_PLUS_IM, opmap.K_MINUS_RE, opmap.K_MINUS_IM, opmap.TORQUE])


@jit
def _powers(zc, zs, f_c, f_s, q, lam, theta, cp, v_a, v_b, omega, torque, speed, load, powers):
    """Power flows [W] of the state into ``powers``: P_L_ELEC the electrical input P_em + P_diel (5.18, 5.21),
    P_L_STATOR the stator-side losses (dielectric, piezoelectric, stator damping: 5.21-5.24), P_L_CONTACT what
    the contact takes from the stator wave, -½ Re((iωZ)ᴴ F), and from the rotor, -τ Ω (its dissipation), and
    P_L_LOAD the power into the load's constant, viscous and external parts (the spring's is stored).
    """
    iw = 1j * omega
    p_em = 0.5 * (np.conj(v_a) * iw * (zc * theta[0, 0] + zs * theta[1, 0])
                  + np.conj(v_b) * iw * (zc * theta[0, 1] + zs * theta[1, 1])).real
    p_diel = 0.5 * (np.conj(v_a) * iw * cp[0] * v_a + np.conj(v_b) * iw * cp[1] * v_b).real
    rate_c, rate_s = np.conj(iw * zc), np.conj(iw * zs)
    drive_work = 0.5 * (rate_c * q[0] + rate_s * q[1]).real
    damping = 0.5 * (rate_c * lam[0] * zc + rate_s * lam[1] * zs).real
    powers[P_L_ELEC] = p_em + p_diel
    powers[P_L_STATOR] = p_em - drive_work + p_diel + damping
    powers[P_L_CONTACT] = -0.5 * (rate_c * f_c + rate_s * f_s).real - torque * speed
    powers[P_L_LOAD] = (load[0] + load[1] * speed + load[4]) * speed


@jit
def _advance(state, n_steps, dt, maps, g_v, g_ts, lam_tab, theta_tab, cp_tab, v_a, v_b, freq, enabled, temp_s, temp_r,
             crest_factor, a_min, fric, inertia, load, reuse, out, cache, ledger):
    """Integrate ``n_steps`` steps of ``dt`` [s] with constant drive and temperatures (see module docstring).

    With a wave, envelope, speed and angle y = (Z, Ω, θ) take exponential Rosenbrock-Euler steps together,
    y' = y + h φ₁(h J) G(y), with the Jacobian J of the right-hand side G (exact for the linear part, stable
    for the stiff contact coupling and the sub-millisecond mechanical time constant J/|dτ/dΩ|). h is halved
    while the wave or the speed ratio would change by more than MAX_CHANGE in one step, or while the step's
    change of the stored mechanical energy (wave, rotor, spring) differs from the trapezoid of its power flows
    (:func:`_powers` at both ends, the end from a map lookup there) by more than ENERGY_TOLERANCE of them.
    With a wave below the map's smallest amplitude, or none, the envelope moves alone (drive, damping and the
    contact's forces at the map's edge coefficients) and the shaft is held or slides by Coulomb friction
    (:func:`_coulomb`).

    J is kept while h and the wave/no-wave case stay the same, a wave is inside the map and the state stays
    within ``reuse`` (relative) of where J was taken: |ΔZ| <= reuse |Z|, |ΔΩ| <= reuse Ω_c with
    Ω_c = 2π f crest_factor |Z| the speed scale of the map (0: a new J every step). Meanwhile the contact
    force F and torque τ in G are their first-order expansion about that point, F_ref + J_F ΔZ..., which J
    already holds: no map lookup, and an error of order reuse² relative (a fixed point moves by as much).

    load = (constant, viscous, stiffness, spring_zero, external); cp_tab: the arrays' capacitances [F]; out
    receives the last step's map outputs; cache: an :func:`opmap.new_cache` of the maps (f and T are fixed
    over the call). ``ledger`` (N_LEDGER) accumulates the energies [J] of :func:`_powers` over the call
    (trapezoidal in time; without a wave the friction's from the shaft's energy balance of each step).
    """
    omega = 2.0 * np.pi * freq
    amp_v = max(abs(v_a), abs(v_b))
    lam = _bilinear(lam_tab, g_v, g_ts, amp_v, temp_s)
    theta = _bilinear(theta_tab, g_v, g_ts, amp_v, temp_s)
    cp = _bilinear(cp_tab, g_v, g_ts, amp_v, temp_s)
    q = np.zeros(2, np.complex128)
    a_top = np.exp(maps[3][maps[3].size - 1])
    if enabled:
        q[0] = theta[0, 0] * v_a + theta[0, 1] * v_b
        q[1] = theta[1, 0] * v_a + theta[1, 1] * v_b
    else:
        v_a = v_b = 0j
    passive = not enabled
    c = -1j / (2.0 * omega)
    jf = np.empty((5, 5))  # the contact's Jacobian at the reference state
    jf_end = np.empty((5, 5))  # at the end of the step being tried
    d_state = np.empty(5)
    jm = np.empty((6, 6))
    phi = np.empty((6, 6))
    work = np.empty((5, 6, 6))
    scale = np.empty(6)
    rhs = np.empty(6)
    dy = np.empty(6)
    detune = np.zeros((4, 4))
    _real(omega * omega - lam[0], detune, 0, 0)
    _real(omega * omega - lam[1], detune, 2, 2)
    jg = np.empty((4, 4))
    js = np.empty(4)
    z_new = np.empty(2, np.complex128)
    p_start = np.empty(N_LEDGER)
    p_end = np.empty(N_LEDGER)
    contact = np.empty(5)  # (Re F_c, Im F_c, Re F_s, Im F_s, τ) of a state
    total = n_steps * dt
    elapsed = 0.0
    h = dt
    ref_h = 0.0  # the step φ₁ was taken for (none yet)
    ref_zc = ref_zs = 0j
    ref_speed = 0.0
    ref_wave = False
    ref_fc = ref_fs = 0j
    ref_torque = ref_d_torque = 0.0
    looked_up = False  # jf, ref_* hold a lookup at the present state
    have_ref = False
    while elapsed < total * (1.0 - 1e-12):
        h = min(h, total - elapsed)
        zc = state[ZC_RE] + 1j * state[ZC_IM]
        zs = state[ZS_RE] + 1j * state[ZS_IM]
        speed = state[SPEED]
        angle = state[ANGLE]
        size = max(np.sqrt(abs(zc) ** 2 + abs(zs) ** 2), a_min)
        crest = omega * crest_factor * size
        major = 0.5 * max(abs(zc + 1j * zs), abs(zc - 1j * zs))
        # the rotor follows the map's torque only where the map holds: below its smallest amplitude (or with
        # no wave) it is held or slides by Coulomb friction, which an explicit step of the map's torque, blended
        # into friction steep in Ω, would make jump across zero speed without losing energy
        wave = major >= a_min
        # near where J was taken, not across the threshold (J changes form)
        near = (have_ref and wave == ref_wave
                and np.sqrt(abs(zc - ref_zc) ** 2 + abs(zs - ref_zs) ** 2) <= reuse * size
                and abs(speed - ref_speed) <= reuse * crest)
        if not near and not looked_up:
            _lookup(maps, freq, temp_r, zc, zs, speed, crest_factor, a_min, fric, passive, out, jf, cache, contact)
            ref_zc, ref_zs, ref_speed, ref_wave = zc, zs, speed, wave
            ref_fc, ref_fs = contact[0] + 1j * contact[1], contact[2] + 1j * contact[3]
            ref_torque, ref_d_torque = contact[4], jf[4, 4]
            looked_up = have_ref = True
        _expand(jf, zc - ref_zc, zs - ref_zs, speed - ref_speed, ref_fc, ref_fs, ref_torque, d_state, contact)
        f_c, f_s, torque = contact[0] + 1j * contact[1], contact[2] + 1j * contact[3], contact[4]
        _powers(zc, zs, f_c, f_s, q, lam, theta, cp, v_a, v_b, omega, torque, speed, load, p_start)
        t_load = load[0] + load[1] * speed + load[2] * (angle - load[3]) + load[4]
        # G_Z = c (Q + F(Z) + (ω² - Λ) Z)
        g_c = c * (q[0] + f_c + (omega * omega - lam[0]) * zc)
        g_s_ = c * (q[1] + f_s + (omega * omega - lam[1]) * zs)
        if h != ref_h or looked_up or wave != ref_wave:
            # h J: J_ZZ = R(c) (J_F + diag(R(ω² - λ_c), R(ω² - λ_s))), J_ZΩ = R(c) dF/dΩ; with a wave
            # J dΩ/dt = τ_int(Z, Ω) - τ_load(Ω, θ), dθ/dt = Ω
            _times_c(c, jf, detune, jg, js)
            for i in range(6):
                for j in range(6):
                    jm[i, j] = 0.0
            for i in range(4):
                for j in range(4):
                    jm[i, j] = h * jg[i, j]
            if wave:
                for i in range(4):
                    jm[i, 4] = h * js[i]
                    jm[4, i] = h * jf[4, i] / inertia
                jm[4, 4] = h * (ref_d_torque - load[1]) / inertia
                jm[4, 5] = -h * load[2] / inertia
                jm[5, 4] = h
            _balance(jm, scale)
            _phi1(jm, phi, work)
            for i in range(6):
                for j in range(6):
                    phi[i, j] *= scale[i] / scale[j]
            ref_h = h
        rhs[0], rhs[1], rhs[2], rhs[3] = h * g_c.real, h * g_c.imag, h * g_s_.real, h * g_s_.imag
        rhs[4] = h * (torque - t_load) / inertia if wave else 0.0
        rhs[5] = h * speed if wave else 0.0
        for i in range(6):
            acc = 0.0
            for j in range(6):
                acc += phi[i, j] * rhs[j]
            dy[i] = acc
        z_new[0] = zc + (dy[0] + 1j * dy[1])
        z_new[1] = zs + (dy[2] + 1j * dy[3])
        # error control: the coefficients are linearised over the step, so keep the relative change of the
        # wave and the change of the speed ratio small (start-up from rest, drive steps); halve the step until
        # they are
        change = np.sqrt(abs(z_new[0] - zc) ** 2 + abs(z_new[1] - zs) ** 2)
        splittable = h > dt / MAX_SPLIT
        if change > MAX_CHANGE * size and splittable:
            h *= 0.5
            continue
        if abs(z_new[0]) + abs(z_new[1]) < 1e-12 * a_top:  # the wave has died out: no denormals
            z_new[0] = z_new[1] = 0.0
        if wave:
            new_speed, new_angle = speed + dy[4], angle + dy[5]
            if abs(new_speed - speed) > MAX_CHANGE * crest and splittable:
                h *= 0.5
                continue
            # the end of the step: a lookup there unless it stays near the reference (then the expansion)
            end_near = (np.sqrt(abs(z_new[0] - ref_zc) ** 2 + abs(z_new[1] - ref_zs) ** 2) <= reuse * size
                        and abs(new_speed - ref_speed) <= reuse * crest)
            if end_near:
                _expand(jf, z_new[0] - ref_zc, z_new[1] - ref_zs, new_speed - ref_speed, ref_fc, ref_fs, ref_torque,
                        d_state, contact)
            else:
                _lookup(maps, freq, temp_r, z_new[0], z_new[1], new_speed, crest_factor, a_min, fric, passive, out,
                        jf_end, cache, contact)
            _powers(z_new[0], z_new[1], contact[0] + 1j * contact[1], contact[2] + 1j * contact[3], q, lam, theta,
                    cp, v_a, v_b, omega, contact[4], new_speed, load, p_end)
            # the stored mechanical energy's change against the trapezoid of the power flows into it
            stored = (0.5 * omega * omega * (abs(z_new[0]) ** 2 + abs(z_new[1]) ** 2 - abs(zc) ** 2 - abs(zs) ** 2)
                      + 0.5 * inertia * (new_speed * new_speed - speed * speed)
                      + 0.5 * load[2] * ((new_angle - load[3]) ** 2 - (angle - load[3]) ** 2))
            flow = 0.0
            scale_flow = 0.0
            for p_ in (p_start, p_end):
                into = p_[P_L_ELEC] - p_[P_L_STATOR] - p_[P_L_CONTACT] - p_[P_L_LOAD]
                flow += 0.5 * h * into
                scale_flow += 0.5 * h * (abs(p_[P_L_ELEC]) + abs(p_[P_L_STATOR]) + abs(p_[P_L_CONTACT])
                                         + abs(p_[P_L_LOAD]))
            flow -= 0.5 * h * load[2] * ((angle - load[3]) * speed + (new_angle - load[3]) * new_speed)
            if abs(stored - flow) > ENERGY_TOLERANCE * scale_flow and splittable:
                h *= 0.5
                continue
            for i in range(N_LEDGER):
                ledger[i] += 0.5 * h * (p_start[i] + p_end[i])
            if not end_near:  # the end's lookup is the next step's reference
                for i in range(5):
                    for j in range(5):
                        jf[i, j] = jf_end[i, j]
                ref_zc, ref_zs, ref_speed, ref_wave = z_new[0], z_new[1], new_speed, True
                ref_fc, ref_fs = contact[0] + 1j * contact[1], contact[2] + 1j * contact[3]
                ref_torque, ref_d_torque = contact[4], jf[4, 4]
            looked_up = not end_near
            state[LOCKED] = 0.0
            out[O_TORQUE] = contact[4]
        else:
            new_speed, new_angle, held, friction = _coulomb(speed, angle, h, inertia, load, fric)
            # the stator keeps the contact's forces (the map's edge coefficients), which take energy from the
            # wave: the stator's side and that at both ends; the friction takes what the shaft loses in the step
            f_ce = f_se = 0j
            if abs(z_new[0]) + abs(z_new[1]) > 0.0:
                _lookup(maps, freq, temp_r, z_new[0], z_new[1], new_speed, crest_factor, a_min, fric, passive, out,
                        jf_end, cache, contact)
                f_ce, f_se = contact[0] + 1j * contact[1], contact[2] + 1j * contact[3]
            _powers(z_new[0], z_new[1], f_ce, f_se, q, lam, theta, cp, v_a, v_b, omega, 0.0, 0.0, load, p_end)
            for i in (P_L_ELEC, P_L_STATOR):
                ledger[i] += 0.5 * h * (p_start[i] + p_end[i])
            wave_work = 0.5 * h * (p_start[P_L_CONTACT] + torque * speed + p_end[P_L_CONTACT])  # from the wave
            load_work = 0.5 * h * ((load[0] + load[1] * speed + load[4]) * speed
                                   + (load[0] + load[1] * new_speed + load[4]) * new_speed)
            spring = 0.5 * load[2] * ((new_angle - load[3]) ** 2 - (angle - load[3]) ** 2)
            ledger[P_L_LOAD] += load_work
            ledger[P_L_CONTACT] += (wave_work + 0.5 * inertia * (speed * speed - new_speed * new_speed) - load_work
                                    - spring)
            state[LOCKED] = 1.0 if held else 0.0
            out[O_TORQUE] = friction
            looked_up = False
        state[ZC_RE], state[ZC_IM] = z_new[0].real, z_new[0].imag
        state[ZS_RE], state[ZS_IM] = z_new[1].real, z_new[1].imag
        state[SPEED] = new_speed
        state[ANGLE] = new_angle
        out[O_LOAD] = load[0] + load[1] * new_speed + load[2] * (new_angle - load[3]) + load[4]
        elapsed += h
        h = min(2.0 * h, dt)
    # every output channel (losses, rotor response, fractions) for the final state
    torque_out = out[O_TORQUE]
    _lookup(maps, freq, temp_r, state[ZC_RE] + 1j * state[ZC_IM], state[ZS_RE] + 1j * state[ZS_IM], state[SPEED],
            crest_factor, a_min, fric, passive, out, np.empty((0, 0)), cache, contact, ALL_CHANNELS)
    out[O_TORQUE] = torque_out
    out[O_LOAD] = load[0] + load[1] * state[SPEED] + load[2] * (state[ANGLE] - load[3]) + load[4]


@jit
def _lookup(maps, freq, temp_r, zc, zs, speed, crest_factor, a_min, fric, passive, out, jac, cache, contact,
            channels=_WAVE_CHANNELS):
    """:func:`_contact` at (Z, Ω) with the Jacobian into ``jac`` (its (4, 4) entry is dτ/dΩ) and (Re F_c,
    Im F_c, Re F_s, Im F_s, τ) into ``contact``: F(Z) = K Z, K = [[p, r], [-r, p]] from k± (wave basis → c, s)."""
    k_plus, k_minus, torque, d_torque = _contact(maps, freq, temp_r, zc, zs, speed, crest_factor, a_min, fric,
                                                 passive, out, jac, channels, cache)
    p = 0.5 * (k_plus + k_minus)
    r = 0.5j * (k_plus - k_minus)
    f_c, f_s = p * zc + r * zs, -r * zc + p * zs
    contact[0], contact[1], contact[2], contact[3], contact[4] = f_c.real, f_c.imag, f_s.real, f_s.imag, torque
    if jac.shape[0] == 5:
        jac[4, 4] = d_torque


@jit
def _expand(jf, d_zc, d_zs, d_speed, ref_fc, ref_fs, ref_torque, d_state, contact):
    """The contact's first-order expansion about a reference, F_ref + J_F Δ, into ``contact`` (as
    :func:`_lookup`'s)."""
    d_state[0], d_state[1], d_state[2], d_state[3], d_state[4] = d_zc.real, d_zc.imag, d_zs.real, d_zs.imag, d_speed
    for i in range(5):
        acc = 0.0
        for j in range(5):
            acc += jf[i, j] * d_state[j]
        contact[i] = acc
    contact[0] += ref_fc.real
    contact[1] += ref_fc.imag
    contact[2] += ref_fs.real
    contact[3] += ref_fs.imag
    contact[4] += ref_torque


@jit
def _coulomb(speed, angle, h, inertia, load, fric):
    """One backward-Euler step of J dΩ/dt = -τ_f - τ_load(Ω, θ) under Coulomb friction |τ_f| <= ``fric`` (set
    valued at rest: static friction holds the shaft while the load is within it, Karnopp), θ by the trapezoid.

    Returns (Ω, θ, held, τ_int): the speed and angle at the end of the step, whether the shaft is at rest
    there, and the interface torque then [N m].
    """
    # τ_load at the end of the step is linear in its speed x: rest + slope x
    rest = load[0] + load[2] * (angle + 0.5 * h * speed - load[3]) + load[4]
    slope = load[1] + 0.5 * h * load[2]
    drive = inertia * speed / h - rest  # what friction must balance to stop the shaft within the step
    if abs(drive) <= fric:
        return 0.0, angle + 0.5 * h * speed, True, rest
    friction = fric if drive > 0.0 else -fric
    x = (drive - friction) / (inertia / h + slope)
    return x, angle + 0.5 * h * (speed + x), False, -friction


class MotorSimulator:
    """Time-domain motor on an operating-point map (module docstring).

    Parameters
    ----------
    opmap : opmap.OperatingMap
    thermal : thermal.ThermalParameters
    dt : float
        Physics step [s].
    ambient : float
        Ambient temperature [K].
    forced_air : bool
    air_temperature : float, optional
        Cooling-air temperature [K] (default: ambient).

    Attributes
    ----------
    jacobian_reuse : float
        Relative change of the state within which a step keeps the last Jacobian and expands the contact
        about where it was taken (:data:`JACOBIAN_REUSE`; 0: a new Jacobian and a map lookup every step).
    """

    def __init__(self, opmap_, thermal, dt=1e-3, ambient=295.15, forced_air=False, air_temperature=None):
        self.map = opmap_
        self.dt = float(dt)
        self.thermal = ThermalNetwork(thermal, ambient, forced_air, air_temperature)
        self.state = np.zeros(N_STATE)
        self.out = np.zeros(N_OUT)
        self.drive = None  # output off
        self._frequency = float(opmap_.frequency.mean())  # carrier kept when the output is off
        self.load = Load()
        self.time = 0.0
        self.jacobian_reuse = JACOBIAN_REUSE
        c = opmap_.constants
        self._crest = float(c["crest_factor"])
        self._fric = float(c["friction_torque"])
        self._a_min = float(opmap_.amplitude[0])
        # linear data over (drive level, stator temperature): Λ_s, Θ̃, C_p, Θ̃_sensor, C_sensor (empty: no sensor)
        no_sensor = opmap_.theta_sensor is None
        self._tables = (np.ascontiguousarray(opmap_.lam_s), np.ascontiguousarray(opmap_.theta),
                        np.ascontiguousarray(opmap_.cp),
                        np.zeros((0, 0, 2), complex) if no_sensor else np.ascontiguousarray(opmap_.theta_sensor),
                        np.zeros((0, 0), complex) if no_sensor else np.ascontiguousarray(opmap_.c_sensor))
        self._electrical_out = np.empty(9, complex)
        self._electrical = None
        self._phasors = (0j, 0j)
        self._heat, self._heat_time = [0.0, 0.0], 0.0
        self.energy = Energy()
        self._ledger = np.zeros(N_LEDGER)
        self._period = (0.0, (0.0, 0.0, 0.0, 0.0), 0.0)
        self._rotor_inertia = float(c["rotor_inertia"])
        self._maps = opmap_.kernel_arrays()
        self._cache = opmap.new_cache(self._maps[0], self._maps[5])
        self._g_v = np.ascontiguousarray(opmap_.voltage, dtype=float)
        self._g_ts = np.ascontiguousarray(opmap_.temperature, dtype=float)
        self._a_top = float(opmap_.amplitude[-1])
        self._lam_r_mean = opmap_.lam_r.real.mean(axis=1)  # rotor eigenvalue, mean of the pair, per temperature
        self._settle_outputs()

    # ---- inputs -------------------------------------------------------------------------------------
    def set_drive(self, drive):
        """Apply a :class:`~.drive.Drive` from now on (its fundamental), or None: output off."""
        self.drive = drive
        if drive is not None:
            self._frequency = float(drive.frequency)
            v_a, v_b = drive.phasors()
            self._phasors = (complex(v_a), complex(v_b))
        else:
            self._phasors = (0j, 0j)
        self._electrical = None  # the terminals change with the drive at once

    @property
    def frequency(self):
        """Drive frequency [Hz] (the last one applied while the output is off)."""
        return self._frequency

    def set_load(self, load):
        """A new :class:`Load` from now on; a changed inertia or spring changes the stored energy (work done
        from outside: :attr:`Energy.external`)."""
        before = self.stored_energy()
        self.load = load
        self.energy.external += self.stored_energy().total - before.total

    def set_thermal_boundary(self, ambient=None, forced_air=None, air_temperature=None):
        """Change ambient [K], forced-air cooling or the cooling-air temperature [K] from now on."""
        self._update_thermal()
        self.thermal.set_boundary(ambient=ambient, forced_air=forced_air, air_temperature=air_temperature)

    def reset(self, keep_position=False):
        """Rotor at rest, no wave, temperatures to ambient (the stored energy's change counts as external)."""
        before = self.stored_energy().total + self._heat[0] + self._heat[1]
        angle = self.state[ANGLE]
        self.state[:] = 0.0
        if keep_position:
            self.state[ANGLE] = angle
        self._heat, self._heat_time = [0.0, 0.0], 0.0
        self.thermal.reset()
        self.energy.external += self.stored_energy().total - before
        self._settle_outputs()

    # ---- stepping -----------------------------------------------------------------------------------
    @property
    def inertia(self):
        return self._rotor_inertia + self.load.inertia

    def step(self, n_steps=1):
        """Advance ``n_steps`` physics steps with the present drive, load and temperatures; the heat they
        dissipate goes into the thermal network every :data:`THERMAL_PERIOD`."""
        temps = self.thermal.temperatures
        ld = self.load
        load = np.array([ld.constant, ld.viscous, ld.stiffness, ld.spring_zero,
                         ld.external if ld.use_external else 0.0])
        v_a, v_b = self._phasors
        ledger = self._ledger
        ledger[:] = 0.0
        spring = self._spring_energy()
        _advance(self.state, int(n_steps), self.dt, self._maps, self._g_v, self._g_ts, self._tables[0],
                 self._tables[1], self._tables[2], v_a, v_b, self._frequency, self.drive is not None,
                 float(temps[0]), float(temps[1]), self._crest, self._a_min, self._fric, self.inertia, load,
                 self.jacobian_reuse, self.out, self._cache, ledger)
        elapsed = n_steps * self.dt
        self.time += elapsed
        e = self.energy
        e.electrical += ledger[P_L_ELEC]
        e.load += ledger[P_L_LOAD]
        e.dissipated += ledger[P_L_STATOR] + ledger[P_L_CONTACT]
        e.contact += ledger[P_L_CONTACT]
        self._period = (elapsed, (ledger[P_L_ELEC], ledger[P_L_LOAD], ledger[P_L_STATOR], ledger[P_L_CONTACT]),
                        self._spring_energy() - spring)
        self._refresh()
        if elapsed > 0.0:
            to_stator = self._contact_shares()[0]
            self._heat[0] += ledger[P_L_STATOR] + to_stator * ledger[P_L_CONTACT]
            self._heat[1] += (1.0 - to_stator) * ledger[P_L_CONTACT]
            self._heat_time += elapsed
            if self._heat_time >= THERMAL_PERIOD * (1.0 - 1e-9):
                self._update_thermal()

    def _update_thermal(self):
        """The heat accumulated since the last update into the network, as its mean power over that time;
        the heat the network gives off meanwhile (trapezoidal) into :attr:`energy`."""
        if self._heat_time > 0.0:
            h = self._heat_time
            before = self._boundary_flux()
            self.thermal.step((self._heat[0] / h, self._heat[1] / h), h)
            self.energy.environment += 0.5 * h * (before + self._boundary_flux())
            self._heat, self._heat_time = [0.0, 0.0], 0.0

    def _boundary_flux(self):
        """Heat flow [W] from the network to ambient (housing) and to the cooling air (stator, rotor)."""
        net, p = self.thermal, self.thermal.params
        t_s, t_r, t_h = net.temperatures
        flux = p.g_housing_ambient * (t_h - net.ambient)
        if net.forced_air:
            flux += p.g_stator_air * (t_s - net.air_temperature) + p.g_rotor_air * (t_r - net.air_temperature)
        return float(flux)

    def _contact_shares(self):
        """(stator, rotor) shares of the contact's heat (:func:`~.thermal.heat_split`: half the friction heat
        each, the polymer and rotor losses to the rotor), as the map's loss channels split it now."""
        o = self.out
        stator, rotor = heat_split(Losses(dielectric=0.0, piezoelectric=0.0, stator=0.0, rotor=o[O_ROTOR_LOSS],
                                          polymer_normal=o[O_NORMAL], polymer_shear=o[O_SHEAR],
                                          friction=o[O_FRICTION]))
        total = stator + rotor
        return (0.5, 0.5) if not total > 0.0 else (stator / total, rotor / total)

    def _refresh(self):
        """Recompute the electrical quantities of the present state and the powers of the last step (their
        means over it; at the present state when it was empty)."""
        self._compute_electrical()
        e, o = self._electrical, self.out
        elapsed, (electrical, load, stator_side, contact), spring = self._period
        if elapsed > 0.0:
            p_in = electrical / elapsed
            p_out = (load + spring) / elapsed
            stator_side, contact = stator_side / elapsed, contact / elapsed
        else:
            p_in, p_out = e[3].real, o[O_LOAD] * self.state[SPEED]
            stator_side = e[4].real + e[5].real + e[6].real
            contact = o[O_FRICTION] + o[O_NORMAL] + o[O_SHEAR] + o[O_ROTOR_LOSS]
        # the breakdown: the means split as the losses are split now
        s_parts = (e[4].real, e[5].real, e[6].real)
        c_parts = (float(o[O_ROTOR_LOSS]), float(o[O_NORMAL]), float(o[O_SHEAR]), float(o[O_FRICTION]))
        s_total, c_total = sum(s_parts), sum(c_parts)
        s_parts = [stator_side * x / s_total for x in s_parts] if s_total > 0.0 else [stator_side, 0.0, 0.0]
        c_parts = [contact * x / c_total for x in c_parts] if c_total > 0.0 else [0.0, 0.0, 0.0, contact]
        self._p_in, self._p_out = float(p_in), float(p_out)
        self._losses = Losses(dielectric=s_parts[0], piezoelectric=s_parts[1], stator=s_parts[2], rotor=c_parts[0],
                              polymer_normal=c_parts[1], polymer_shear=c_parts[2], friction=c_parts[3])

    def _fresh(self):
        """The electrical quantities (:meth:`_compute_electrical`), recomputed if the drive changed since."""
        if self._electrical is None:
            self._refresh()
        return self._electrical

    def _settle_outputs(self):
        """Fill the map outputs for the present state without advancing time."""
        self.step(0)

    # ---- outputs ------------------------------------------------------------------------------------
    def _spring_energy(self):
        return 0.5 * self.load.stiffness * (self.state[ANGLE] - self.load.spring_zero) ** 2

    def stored_energy(self):
        """The :class:`StoredEnergy` now."""
        st, p = self.state, self.thermal.params
        z2 = st[ZC_RE] ** 2 + st[ZC_IM] ** 2 + st[ZS_RE] ** 2 + st[ZS_IM] ** 2
        omega = 2.0 * math.pi * self._frequency
        t_s, t_r, t_h = self.thermal.temperatures
        return StoredEnergy(kinetic=0.5 * self.inertia * st[SPEED] ** 2,
                            spring=self._spring_energy(),
                            wave=0.5 * omega * omega * z2,
                            thermal=p.c_stator * t_s + p.c_rotor * t_r + p.c_housing * t_h + sum(self._heat))

    def linear(self):
        """(λ_s, Θ̃, C_p, Θ̃_sensor, C_sensor) at the present drive level and stator temperature."""
        v, t = self._drive_level(), self.thermal.temperatures[0]
        at = [_bilinear(table, self._g_v, self._g_ts, v, t) for table in self._tables if table.size > 0]
        if len(at) == 3:  # no sensor electrode
            return (*at, None, None)
        lam, theta, cp, sens, c_s = at
        return lam, theta, cp, sens, complex(c_s)

    def _drive_level(self):
        """Drive level the linear data are interpolated at: the larger phase amplitude [V], 0 with the output off."""
        return 0.0 if self.drive is None else float(max(self.drive.amplitude_a, self.drive.amplitude_b))

    @property
    def stator_modal(self):
        """Stator pair (Z_c, Z_s) [m kg^½] (a copy)."""
        return self.state[ZC_RE:ZS_IM + 1].view(np.complex128).copy()  # (Re, Im) pairs in the state's layout

    def voltages(self):
        """Fundamental phasors (V_A, V_B) applied [V]; zero with the output off."""
        return np.array(self._phasors)

    def electrical(self):
        """Electrical quantities: voltages, currents (2.74), sensor voltage (2.61), powers [SI, complex]."""
        e = self._fresh()
        return {
            "voltage": self.voltages(), "current": e[:2].copy(),
            "sensor": None if self.map.theta_sensor is None else complex(e[2]), "input_power": e[3].real,
            "dielectric": e[4].real, "piezoelectric": e[5].real, "stator_loss": e[6].real, "lam": e[7:9].copy(),
        }

    def losses(self):
        """Loss breakdown [W] at the present state (:class:`~..steady_state.performance.Losses`)."""
        self._fresh()
        return self._losses

    def snapshot(self):
        """The motor now, as one SI record (:class:`~.snapshot.MotorSnapshot`)."""
        e = self._fresh().tolist()
        st, o = self.state.tolist(), self.out.tolist()
        c = self.map.constants
        speed, load = st[SPEED], o[O_LOAD]
        zc, zs = complex(st[ZC_RE], st[ZC_IM]), complex(st[ZS_RE], st[ZS_IM])
        plus, minus = abs(0.5 * (zc + 1j * zs)), abs(0.5 * (zc - 1j * zs))
        rc, rs = self._rotor_modal(zc, zs, o)
        r_plus, r_minus = abs(0.5 * (rc + 1j * rs)), abs(0.5 * (rc - 1j * rs))
        t_s, t_r, t_h = self.thermal.temperatures.tolist()
        p_in, p_out = self._p_in, self._p_out
        lam_s = e[7:9]
        return MotorSnapshot(
            t=self.time, speed=speed, position=st[ANGLE], load_torque=load, interface_torque=o[O_TORQUE],
            input_power=p_in, output_power=p_out, efficiency=p_out / p_in if p_in > 0 and p_out > 0 else 0.0,
            losses=self._losses,
            stator_amplitude=abs(c["w_s_mean"]) * (plus + minus), rotor_amplitude=abs(c["w_r_mean"]) * (r_plus + r_minus),
            standing_wave_ratio=min(plus, minus) / max(plus, minus, 1e-300), stator_modal=(zc, zs),
            rotor_modal=(rc, rs), rotor_height=o[O_HEIGHT], contact_fraction=o[O_CONTACT], stick_fraction=o[O_STICK],
            drive_frequency=self._frequency,
            stator_resonance=math.sqrt(0.5 * (lam_s[0].real + lam_s[1].real)) / (2 * math.pi),
            rotor_resonance=math.sqrt(float(np.interp(t_r, self.map.temperature, self._lam_r_mean))) / (2 * math.pi),
            stator_temperature=t_s, rotor_temperature=t_r, housing_temperature=t_h,
            ambient_temperature=self.thermal.ambient, held=st[LOCKED] > 0.5, status=self._status(o),
            terminals=self._terminals(e),
        )

    def _status(self, o):
        """One of :data:`~.snapshot.SOLVER_STATES` for the map outputs ``o``."""
        if self.drive is None or o[O_AMP] < NO_WAVE * self._a_top:
            return "unpowered"
        if o[O_CLAMPED] > 0 or o[O_CONVERGED] < 0.999:
            return "degraded"
        if abs(o[O_SRATIO]) < 0.02 and abs(o[O_LOAD]) > 0:
            return "stalled"
        return "ok"

    def _terminals(self, e):
        """:class:`Terminals` from the electrical quantities ``e`` (:meth:`_compute_electrical`, as a list)."""
        va = self._phasors[0]
        to_a = cmath.exp(-1j * cmath.phase(va)) if va != 0 else 1.0
        ia, ib = e[0], e[1]
        has_sensor = self.map.theta_sensor is not None
        return Terminals(
            sensor_available=has_sensor, sensor_amplitude=abs(e[2]) if has_sensor else math.nan,
            sensor_phase=cmath.phase(e[2] * to_a) if has_sensor else math.nan,
            current_amplitude_a=abs(ia), current_phase_a=cmath.phase(ia * to_a),
            current_amplitude_b=abs(ib), current_phase_b=cmath.phase(ib * to_a), input_power=self._p_in,
        )

    def _compute_electrical(self):
        """The electrical side (:func:`_electrical`) of the present state into ``self._electrical`` (9, complex)."""
        out = self._electrical_out
        _electrical(*self._tables, self._g_v, self._g_ts, self._drive_level(), float(self.thermal.temperatures[0]),
                    self.state[ZC_RE:ZS_IM + 1].view(np.complex128), np.array(self._phasors),
                    2.0 * np.pi * self._frequency, out)
        self._electrical = out

    @staticmethod
    def _rotor_modal(zc, zs, o):
        """Rotor pair (Z_c, Z_s) from the slaved rotor waves b± = r± a± [m kg^½]."""
        plus, minus = 0.5 * (zc + 1j * zs), 0.5 * (zc - 1j * zs)
        r_major = complex(o[O_RP_RE], o[O_RP_IM])
        r_minor = complex(o[O_RM_RE], o[O_RM_IM])
        forward = o[O_DOMINANT] > 0
        b_plus = (r_major if forward else r_minor) * plus
        b_minus = (r_minor if forward else r_major) * minus
        return b_plus + b_minus, -1j * (b_plus - b_minus)
