"""Viscoelastic stick-slip contact laws of the polymer interface (thesis 2.1.2, 2.2.3).

Both laws act per unit contact area at independent contact points: the distributed springs and dampers of
Figure 2.1. Every function takes trajectories of many points at once, shape ``(n_points, n_steps)``, and can
carry derivatives with respect to ``n_dof`` solver unknowns alongside (forward-mode differentiation through
the time march, as NLvib does for its friction element), so the harmonic-balance Jacobian comes out of the
same pass as the residual.
"""

from dataclasses import dataclass

import numpy as np

from ..jit import jit


@dataclass(frozen=True)
class Interface:
    """Distributed spring/damper constants of the polymer layer (2.8), per unit contact area.

    Attributes
    ----------
    k_n, c_n : float
        Normal stiffness [N/m^3] and damping [N s/m^3].
    k_t, c_t : float
        Tangential (shear) stiffness [N/m^3] and damping [N s/m^3].
    mu : float
        Coulomb friction coefficient [-] (2.44).
    """

    k_n: float
    c_n: float
    k_t: float
    c_t: float
    mu: float

    @classmethod
    def from_polymer(cls, e_modulus, g_modulus, poisson, thickness, omega, mu):
        """Springs and dampers from complex moduli, (2.8).

        Parameters
        ----------
        e_modulus, g_modulus : complex
            Elongation and shear moduli E' + iE'', G' + iG'' [Pa].
        poisson : float
            Poisson's ratio of the polymer [-].
        thickness : float
            Polymer layer thickness t [m].
        omega : float
            Drive angular frequency [rad/s] at which the loss moduli are turned into dampers (2.4).
        mu : float
            Friction coefficient [-].
        """
        alpha = (1.0 - poisson) / ((1.0 - 2.0 * poisson) * (1.0 + poisson))
        return cls(
            k_n=alpha * e_modulus.real / thickness,
            c_n=alpha * e_modulus.imag / (omega * thickness),
            k_t=g_modulus.real / thickness,
            c_t=g_modulus.imag / (omega * thickness),
            mu=mu,
        )


@jit
def _march(values, time_fn, fn, coef, proj_re, proj_im, k_n, c_n, k_t, c_t, mu, dt, active,
           g_w, g_v, dg_w, dg_v, loss_normal, loss_friction, contact, stick_frac, f_w_last, f_v_last,
           v_c_last, stick_last):
    # values[q, j, k]: quantity q of point j at step k (0 overlap Δw, 1 its rate, 2 tangential δ); their
    # derivatives are coef[q, j, m] * time_fn[fn[q, m], k] (one time function per unknown),
    # carried for the unknowns listed in ``active`` only.
    n_points = coef.shape[1]
    n_dof = coef.shape[2]
    n_steps = values.shape[2]
    n_proj, n_last = proj_re.shape
    first_last = n_steps - n_last
    relax = 1.0 / (c_t + k_t * dt)
    n_d = active.size
    d_ov = np.zeros(n_dof)
    d_ov_prev = np.zeros(n_dof)
    d_rate = np.zeros(n_dof)
    d_delta = np.zeros(n_dof)
    d_fw = np.zeros(n_dof)
    d_fv = np.zeros(n_dof)
    d_slip = np.zeros(n_dof)
    d_vc = np.zeros(n_dof)
    dfw_last = np.zeros((n_last, n_d))
    dfv_last = np.zeros((n_last, n_d))
    for j in range(n_points):
        loss_normal[j] = 0.0
        loss_friction[j] = 0.0
        contact[j] = 0.0
        stick_frac[j] = 0.0
        ov_prev = 0.0
        slip = 0.0
        vc_prev = 0.0
        for k in range(n_steps):
            ov = values[0, j, k]
            rate = values[1, j, k]
            delta = values[2, j, k]
            for a in range(n_d):
                m = active[a]
                d_ov[a] = coef[0, j, m] * time_fn[fn[0, m], k]
                d_rate[a] = coef[1, j, m] * time_fn[fn[1, m], k]
                d_delta[a] = coef[2, j, m] * time_fn[fn[2, m], k]
            if k == 0:
                ov_prev = ov
                slip = delta  # start unstressed: v_c = 0
                for m in range(n_d):
                    d_ov_prev[m] = d_ov[m]
                    d_slip[m] = d_delta[m]
                    d_vc[m] = 0.0

            # Normal pressure (2.42)-(2.43); the entry sample is weighted by its in-contact fraction.
            trial_n = k_n * ov + c_n * rate
            weight = 0.0
            f_w = 0.0
            if ov > 0.0 and trial_n > 0.0:
                if ov_prev <= 0.0:
                    gap = ov - ov_prev
                    weight = ov / gap
                    f_w = weight * trial_n
                    for m in range(n_d):
                        d_weight = (-ov_prev * d_ov[m] + ov * d_ov_prev[m]) / (gap * gap)
                        d_fw[m] = weight * (k_n * d_ov[m] + c_n * d_rate[m]) + trial_n * d_weight
                else:
                    weight = 1.0
                    f_w = trial_n
                    for m in range(n_d):
                        d_fw[m] = k_n * d_ov[m] + c_n * d_rate[m]
            else:
                for m in range(n_d):
                    d_fw[m] = 0.0
            limit = mu * f_w

            # Friction march (2.44)-(2.55): stick trial with the backward-difference rate (2.51).
            trial_vc = delta - slip
            trial_f = k_t * trial_vc + c_t * (trial_vc - vc_prev) / dt
            sticking = abs(trial_f) <= limit
            if sticking:
                f_v = trial_f
                vc = trial_vc
                for m in range(n_d):
                    d_trial = d_delta[m] - d_slip[m]
                    d_fv[m] = (k_t + c_t / dt) * d_trial - (c_t / dt) * d_vc[m]
                    d_vc[m] = d_trial
            else:
                sign = 1.0 if trial_f > 0.0 else -1.0
                f_v = sign * limit
                vc = (c_t * vc_prev + dt * f_v) * relax
                for m in range(n_d):
                    d_fv[m] = sign * mu * d_fw[m]
                    d_vc[m] = (c_t * d_vc[m] + dt * d_fv[m]) * relax
            slip_before = slip
            slip = delta - vc
            for m in range(n_d):
                d_slip[m] = d_delta[m] - d_vc[m]
                d_ov_prev[m] = d_ov[m]
            vc_prev = vc
            ov_prev = ov

            if k >= first_last:
                i = k - first_last
                for a in range(n_d):
                    dfw_last[i, a] = d_fw[a]
                    dfv_last[i, a] = d_fv[a]
                loss_normal[j] += rate * f_w
                if not sticking:  # the increment has the sign of f_v (2.52)-(2.53); max() drops rounding
                    loss_friction[j] += max(f_v * (slip - slip_before), 0.0) / dt
                contact[j] += weight
                if sticking and weight > 0.0:
                    stick_frac[j] += weight
                f_w_last[j, i] = f_w
                f_v_last[j, i] = f_v
                v_c_last[j, i] = vc
                stick_last[j, i] = sticking and weight > 0.0
        loss_normal[j] /= n_last
        loss_friction[j] /= n_last
        contact[j] /= n_last
        stick_frac[j] /= n_last
        # Projections of the last period (Fourier coefficients) and of its derivatives.
        g_w[j] = proj_re @ f_w_last[j] + 1j * (proj_im @ f_w_last[j])
        g_v[j] = proj_re @ f_v_last[j] + 1j * (proj_im @ f_v_last[j])
        if n_d > 0:
            dg_w[j] = proj_re @ dfw_last + 1j * (proj_im @ dfw_last)
            dg_v[j] = proj_re @ dfv_last + 1j * (proj_im @ dfv_last)


@dataclass(frozen=True)
class Kinematics:
    """Contact-point kinematics linear in the solver unknowns x.

    Every kinematic quantity of point j at step k is q_jk = Σ_m coef[q, j, m] x_m time_fn[fn[q, m], k]:
    each unknown enters each quantity through one shared time function (cos nωt, sin nωt, 1 or t). That
    covers every wave the model uses, since modal displacements, rotor height and rotor angle α_r = Ω t
    all enter the kinematics linearly, and makes the derivatives O(1) per unknown.

    Attributes
    ----------
    time_fn : ndarray, shape (n_fn, n_steps)
        Time functions on the march grid (two periods).
    fn : ndarray of int, shape (3, n_dof)
        Time function of each unknown in the three quantities: overlap Δw = w_s - (w_r + h_r) (2.42) [m],
        its rate [m/s] and the relative tangential displacement δ = v_s - (v_r + α_r r) (2.45) [m].
    coef : ndarray, shape (3, n_points, n_dof)
        Coefficients of each unknown in those quantities at each point.
    projection : ndarray, shape (n_proj, n_last), complex
        Weights turning last-period samples into Fourier coefficients (including 1/n_last).
    dt : float
        Time step [s].
    """

    time_fn: np.ndarray
    fn: np.ndarray
    coef: np.ndarray
    projection: np.ndarray
    dt: float

    def values(self, x):
        """The three quantities at every point and step for unknowns ``x``, shape (3, n_points, n_steps)."""
        n_fn = self.time_fn.shape[0]
        out = np.empty((3, self.coef.shape[1], self.time_fn.shape[1]))
        for q in range(3):
            per_fn = np.zeros((self.coef.shape[1], n_fn))
            np.add.at(per_fn.T, self.fn[q], (self.coef[q] * x).T)
            np.matmul(per_fn, self.time_fn, out=out[q])
        return out


@dataclass(frozen=True)
class PointResponse:
    """Per-point contact response over the last period.

    Attributes
    ----------
    g_w, g_v : ndarray, shape (n_points, n_proj), complex
        Projections (Fourier coefficients) of the normal pressure f_w and traction f_v [Pa].
    dg_w, dg_v : ndarray, shape (n_points, n_proj, n_dof), complex, or None
        Their derivatives with respect to the unknowns (None without ``jacobian``).
    normal_power : ndarray, shape (n_points,)
        <Δẇ f_w> (5.34) per unit area [W/m^2].
    friction_power : ndarray, shape (n_points,)
        <Δv̇ f_v> (5.36) of the march's own slip increments, Σ f_v (Δv^k - Δv^(k-1)) / (n dt) [W/m^2]: in a
        slipping step the increment has the sign of f_v (2.52)-(2.53), so it is never negative.
    contact, stick : ndarray, shape (n_points,)
        Time fractions in contact and sticking in contact [-].
    f_w, f_v, v_c, sticking : ndarray, shape (n_points, n_last)
        Last-period pressure, traction [Pa], shear [m] and stick flags.
    """

    g_w: np.ndarray
    g_v: np.ndarray
    dg_w: np.ndarray
    dg_v: np.ndarray
    normal_power: np.ndarray
    friction_power: np.ndarray
    contact: np.ndarray
    stick: np.ndarray
    f_w: np.ndarray
    f_v: np.ndarray
    v_c: np.ndarray
    sticking: np.ndarray


def march(kin, x, interface, jacobian=True):
    """Viscoelastic contact (2.42)-(2.43) and hysteretic friction (2.44)-(2.55) at every point.

    Each point starts unstressed and is marched over the whole grid (two periods): the arbitrary start
    integrates out in the first (2.2.7), and the last period is projected. Details that differ from the
    thesis's wording, both O(Δt): the stick test uses the backward-difference shear rate (2.51) that the
    stick force uses too, so test and force agree; the sample at which a point enters contact is weighted
    by the fraction of its step in contact (linear interpolation of the Δw = 0 crossing), because the
    viscous term makes the pressure jump at the leading edge (Figure 5.5) and the discretised force would
    otherwise jump each time a crossing passes a sample, leaving Newton without an exact root.

    Parameters
    ----------
    kin : Kinematics
    x : ndarray, shape (n_dof,)
        Solver unknowns.
    interface : Interface
    jacobian : bool or array of int
        Carry the derivatives (forward mode) through the march: for all unknowns (True), none (False) or
        the listed unknowns (the columns of the derivative arrays then follow that list).

    Returns
    -------
    PointResponse
    """
    _, n_points, n_dof = kin.coef.shape
    n_proj, n_last = kin.projection.shape
    if jacobian is True:
        active = np.arange(n_dof)
    elif jacobian is False:
        active = np.zeros(0, np.int64)
    else:
        active = np.asarray(jacobian, np.int64)
    n_d = active.size
    g_w = np.empty((n_points, n_proj), complex)
    g_v = np.empty_like(g_w)
    dg_w = np.empty((n_points, n_proj, n_d), complex)
    dg_v = np.empty_like(dg_w)
    per_point = [np.empty(n_points) for _ in range(4)]
    last = [np.empty((n_points, n_last)) for _ in range(3)]
    sticking = np.empty((n_points, n_last), np.bool_)
    _march(kin.values(x), kin.time_fn, kin.fn, kin.coef, np.ascontiguousarray(kin.projection.real),
           np.ascontiguousarray(kin.projection.imag), interface.k_n, interface.c_n,
           interface.k_t, interface.c_t, interface.mu, kin.dt, active, g_w, g_v, dg_w, dg_v, *per_point,
           *last, sticking)
    if n_d == 0:
        dg_w = dg_v = None
    return PointResponse(g_w, g_v, dg_w, dg_v, *per_point, *last, sticking)


def periodic_derivative(samples, omega):
    """Time derivative of samples spanning one period, by FFT [unit/s]."""
    n = samples.shape[-1]
    k = np.fft.rfftfreq(n, d=1.0 / n)
    if n % 2 == 0:
        k[-1] = 0.0  # the Nyquist term has no well-defined derivative
    return np.fft.irfft(1j * omega * k * np.fft.rfft(samples, axis=-1), n=n, axis=-1)


def simpson_weights(n):
    """Composite Simpson weights on ``n`` (odd) equally spaced points over [0, 1] (radial rule of 5.1.3)."""
    if n < 3 or n % 2 == 0:
        raise ValueError(f"Simpson's rule needs an odd number of points >= 3, got {n}")
    w = np.ones(n)
    w[1:-1:2] = 4.0
    w[2:-1:2] = 2.0
    return w / (3.0 * (n - 1))
