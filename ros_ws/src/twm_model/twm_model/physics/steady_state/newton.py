"""Damped Newton iteration shared by every steady-state solve (thesis 2.2.7, 5.1.3).

The thesis solved (2.76) with MATLAB's fsolve (Gauss-Newton, quadcubic line search). Here one iteration
serves the ideal and the non-ideal harmonic balance, the slaved rotor of the contact tables and the
corrector of the continuation: Newton steps on scaled unknowns and residuals, optionally Broyden's update
between Jacobian evaluations, and a non-monotone backtracking line search (Grippo-Lampariello-Lucidi). The
contact function is only piecewise smooth (stick/slip and contact switch at discrete time steps), so a full
step may briefly raise the residual; a step is accepted when the scaled residual 2-norm falls below the
largest of the last few.
"""

from dataclasses import dataclass

import numpy as np

#: Non-monotone line-search memory [iterations] and the shortest step tried [-].
WINDOW = 4
MIN_STEP = 1.0 / 64


@dataclass(frozen=True)
class Result:
    """Outcome of :func:`solve`.

    Attributes
    ----------
    x : ndarray
        Last iterate (unscaled unknowns).
    residual : ndarray
        Unscaled residual at ``x``.
    response : object
        What the residual function returned alongside (the contact response at ``x``).
    jacobian : ndarray
        Scaled Jacobian (or its Broyden estimate) at ``x``, reusable for a warm start.
    converged : bool
        Scaled residual max-norm below the tolerance.
    iterations, jacobian_evaluations : int
    norm : float
        Scaled residual max-norm at ``x``.
    message : str
    """

    x: np.ndarray
    residual: np.ndarray
    response: object
    jacobian: np.ndarray
    converged: bool
    iterations: int
    jacobian_evaluations: int
    norm: float
    message: str


def solve(fun, x0, x_scale, r_scale, jacobian=None, broyden=False, tol=1e-9, max_iter=40, admissible=None,
          window=WINDOW):
    """Solve fun(x) = 0 from ``x0``.

    Parameters
    ----------
    fun : callable
        ``fun(x, with_jacobian) -> (residual, jacobian or None, response)``, unscaled.
    x0 : array_like
        Start.
    x_scale, r_scale : ndarray
        Scales of the unknowns and the residuals (x = x_scale·ξ, r = r_scale·ρ); the iteration and the
        tolerance work on ξ and ρ.
    jacobian : ndarray, optional
        A scaled Jacobian to start from (e.g. a neighbour's); default: evaluate one at ``x0``.
    broyden : bool
        Between Jacobian evaluations, update the Jacobian by Broyden's (good) rank-one formula; a fresh one is
        evaluated when the line search fails on a stale estimate. False: a fresh Jacobian every step.
    tol : float
        Tolerance on the scaled residual max-norm.
    max_iter : int
    admissible : callable, optional
        ``admissible(x) -> bool``; trial points outside the domain (e.g. a negative wave amplitude) are
        shortened like rejected steps.
    window : int
        Line-search memory (1: monotone).

    Returns
    -------
    Result
    """
    x = np.array(x0, dtype=float)
    evaluations = 0
    if jacobian is None:
        res, jac, resp = fun(x, True)
        jac_s = jac * x_scale[None, :] / r_scale[:, None]
        evaluations += 1
        fresh = True
    else:
        res, _, resp = fun(x, False)
        jac_s = jacobian
        fresh = False
    f = res / r_scale
    history = [np.linalg.norm(f)]
    message = "maximum iterations reached"
    it = 0
    while it < max_iter:
        if np.max(np.abs(f)) < tol:
            message = "converged"
            break
        it += 1
        try:
            step = -np.linalg.solve(jac_s, f)
        except np.linalg.LinAlgError:
            step = None
        accepted = None
        if step is not None and np.all(np.isfinite(step)):
            reference = max(history[-window:])
            t = 1.0
            while t >= MIN_STEP:
                trial = x + t * step * x_scale
                if admissible is None or admissible(trial):
                    t_res, t_jac, t_resp = fun(trial, not broyden)
                    t_f = t_res / r_scale
                    t_norm = np.linalg.norm(t_f)
                    if t_norm < (1.0 - 1e-4 * t) * reference:
                        accepted = (t, trial, t_res, t_f, t_jac, t_resp, t_norm)
                        break
                t *= 0.5
        if accepted is None:
            if fresh or not broyden:
                message = "line search failed" if step is not None else "singular Jacobian"
                break
            res, jac, resp = fun(x, True)  # the Broyden estimate went stale: refresh it
            jac_s = jac * x_scale[None, :] / r_scale[:, None]
            evaluations += 1
            fresh = True
            continue
        t, x_new, res, f_new, t_jac, resp, norm = accepted
        if broyden:
            s = t * step
            jac_s = jac_s + np.outer(f_new - f - jac_s @ s, s) / (s @ s)
            fresh = False
        else:
            jac_s = t_jac * x_scale[None, :] / r_scale[:, None]
            evaluations += 1
        x, f = x_new, f_new
        history.append(norm)
    norm = float(np.max(np.abs(f)))
    return Result(x=x, residual=res, response=resp, jacobian=jac_s, converged=bool(norm < tol), iterations=it,
                  jacobian_evaluations=evaluations, norm=norm, message=message if norm >= tol else "converged")
