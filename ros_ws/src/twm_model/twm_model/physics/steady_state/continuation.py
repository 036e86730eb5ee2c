"""Pseudo-arclength continuation of a one-parameter family of steady states (Keller).

A speed-torque curve is traced by its load torque only up to where the torque stops growing: at a fold of
the curve the load no longer fixes the state. Arclength continuation parameterises the branch by its
length in the scaled (state, parameter) space instead, so it passes folds in the parameter and in any
unknown alike. Each step predicts along the tangent and corrects with the shared Newton iteration on the
residual bordered by the arclength condition t·(u - u_pred) = 0 (u: scaled unknowns and parameter).
"""

from dataclasses import dataclass

import numpy as np

from . import newton


@dataclass(frozen=True)
class Step:
    """One accepted point of a branch: unknowns ``y``, parameter ``p``, the residual function's response,
    the unit tangent (scaled) and the corrector's iteration count."""

    y: np.ndarray
    p: float
    response: object
    tangent: np.ndarray
    iterations: int


def _scaled(fun, y_scale, p_scale, r_scale):
    """fun(y, p) on scaled u = (y / y_scale, p / p_scale): residual and Jacobian, both scaled."""
    n = y_scale.size

    def scaled(u, with_jacobian=True):
        y, p = u[:n] * y_scale, u[n] * p_scale
        res, j_y, j_p, resp = fun(y, p, with_jacobian)
        f = res / r_scale
        if not with_jacobian:
            return f, None, resp
        jac = np.empty((n, n + 1))
        jac[:, :n] = j_y * y_scale[None, :] / r_scale[:, None]
        jac[:, n] = j_p * p_scale / r_scale
        return f, jac, resp

    return scaled


def _tangent(jac, previous):
    """Unit null vector of the n x (n+1) Jacobian, oriented along ``previous``."""
    bordered = np.vstack([jac, previous])
    rhs = np.zeros(jac.shape[1])
    rhs[-1] = 1.0
    t = np.linalg.solve(bordered, rhs)
    t /= np.linalg.norm(t)
    return t if t @ previous >= 0.0 else -t


def arclength(fun, y0, p0, y_scale, p_scale, r_scale, direction=1.0, ds=0.04, ds_min=2e-3, ds_max=0.1,
              max_steps=200, stop=None, tol=1e-9, max_iter=12):
    """Trace the branch of fun(y, p) = 0 through the converged point (y0, p0).

    Parameters
    ----------
    fun : callable
        ``fun(y, p, with_jacobian) -> (residual (n,), dres/dy (n, n) or None, dres/dp (n,) or None, response)``.
    y0, p0 : ndarray, float
        A converged start.
    y_scale, p_scale, r_scale : ndarray, float, ndarray
        Scales of the unknowns, the parameter and the residuals; step lengths are in scaled units.
    direction : float
        Initial sense of the parameter (+1: increasing).
    ds, ds_min, ds_max : float
        Initial, smallest and largest step length (scaled). A step whose corrector fails is halved; below
        ``ds_min`` the continuation stops.
    max_steps : int
    stop : callable, optional
        ``stop(steps) -> str or None`` after each accepted step (the list so far); a string ends the branch
        with that reason.
    tol : float
        Corrector tolerance on the scaled residual max-norm.
    max_iter : int
        Corrector iterations per step.

    Returns
    -------
    steps : list of Step
        The start first.
    reason : str
        Why the branch ended: the ``stop`` reason, "solver failure" (step length below ``ds_min``) or
        "maximum steps".
    """
    scaled = _scaled(fun, np.asarray(y_scale, float), float(p_scale), np.asarray(r_scale, float))
    n = len(y0)
    u = np.concatenate([np.asarray(y0, float) / y_scale, [p0 / p_scale]])
    f, jac, resp = scaled(u)
    guide = np.zeros(n + 1)
    guide[-1] = np.sign(direction) or 1.0
    t = _tangent(jac, guide)
    steps = [Step(u[:n] * y_scale, u[n] * p_scale, resp, t, 0)]
    while len(steps) < max_steps:
        predicted = u + ds * t
        tangent = t

        def bordered(v, with_jacobian, tangent=tangent, predicted=predicted):
            f_v, j_v, r_v = scaled(v, with_jacobian)
            res = np.append(f_v, tangent @ (v - predicted))
            if not with_jacobian:
                return res, None, r_v
            return res, np.vstack([j_v, tangent]), r_v

        out = newton.solve(bordered, predicted, np.ones(n + 1), np.ones(n + 1), tol=tol, max_iter=max_iter)
        if not out.converged:
            ds *= 0.5
            if ds < ds_min:
                return steps, "solver failure"
            continue
        v = out.x
        t_new = _tangent(out.jacobian[:n], tangent)
        u, t = v, t_new
        steps.append(Step(u[:n] * y_scale, u[n] * p_scale, out.response, t, out.iterations))
        if stop is not None:
            reason = stop(steps)
            if reason:
                return steps, reason
        if out.iterations <= 3:
            ds = min(1.4 * ds, ds_max)
        elif out.iterations >= 7:
            ds *= 0.7
    return steps, "maximum steps"
