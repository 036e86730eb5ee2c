"""Speed-torque curves (thesis 4.1-4.4, 5.5): the steady states from no load to where the branch ends.

A curve starts from a no-load steady state and follows its branch by arclength continuation in the load
torque (:mod:`.continuation`), through folds, until the rotor stops. The load a torque-controlled brake can
hold ("stall torque", Table 4.1: "the largest stable measured torque") is the largest torque on the branch
(past a fold a brake's load makes the speed jump to the next stable part), and every stall says why it is
there:

* ``friction capacity``: the whole contact slips (stick fraction below :data:`CAPACITY_SLIP`); the torque is
  the interface's μ f r limit (3.11);
* ``fold``: the torque has its maximum at a turning point with part of the contact still sticking: beyond
  it the branch needs less torque at lower speed (unstable under a constant load) or returns to no load;
* ``zero speed``: the rotor comes to rest while part of the contact sticks (no fold);
* ``solver failure``: continuation and the cold restarts beyond its last point (:data:`RESTART_STEPS`)
  found no further steady state.

A drive can have several no-load steady states (the contact stiffens the stator's resonance, which then
folds over). :func:`no_load_states` collects those met by continuation in the drive frequency from above,
the way a driver sweeps down toward resonance (and a motor started from rest settles in), and the cold
start's, and traces a curve from each. Two no-load states can be the two ends of one loop through a fold:
each curve then runs from its own no-load state to that fold. With strong contact (two faces) there can be a
locked state too, the polymer compressed all round and the wave too small to lift it: it is reported after
the running ones.
"""

from dataclasses import dataclass, field

import numpy as np

from . import continuation
from .ideal import IdealBranch
from .nonideal import DEFAULT_GRID, NonIdealBranch, solve_path

#: Stick fraction of the in-contact area-time below which the contact is at its friction capacity.
CAPACITY_SLIP = 0.05
#: Loads beyond a failed continuation's last point at which a cold start is tried, in units of μ f r.
RESTART_STEPS = (0.02, 0.04, 0.08)
#: A fold: the torque falls by more than this fraction of μ f r below its running maximum.
FOLD_DROP = 1e-3
#: A state is unstable under a constant load where its speed rises with the load faster than this fraction of
#: the no-load speed per μ f r.
UNSTABLE_SLOPE = 1e-3
#: A no-load state in contact over more than this fraction of the annulus-period is locked (module docstring).
LOCKED_CONTACT = 0.999
#: No-load search in frequency: from this factor above the drive frequency down to (1 - FREQUENCY_BEYOND).
FREQUENCY_START = 1.04
FREQUENCY_BEYOND = 0.02


@dataclass(frozen=True)
class Curve:
    """One branch of steady states from no load, in order along the branch.

    Attributes
    ----------
    points : tuple of OperatingPoint
        Converged states of positive speed, no load first.
    stable : ndarray of bool
        Points where the speed does not rise with the load: the states a constant load can hold. Where the
        branch turns (a fold in the load, or in the speed) a slowly growing load makes the motor jump to the
        next stable part at the same load; the metrics below are taken over the stable points.
    stall_torque : float
        Largest load on the branch [N m] (at Ω = 0 when it rises all the way).
    end : str
        ``friction capacity``, ``fold``, ``zero speed`` or ``solver failure`` (module docstring).
    detail : str
        How the continuation ended and where it was restarted.
    friction_torque : float
        μ f r of the contact (3.11), all faces [N m].
    restarts : tuple of float
        Loads at which a cold start resumed the branch after continuation failed [N m].
    """

    points: tuple
    stable: np.ndarray
    stall_torque: float
    end: str
    detail: str
    friction_torque: float
    restarts: tuple = field(default=())

    def _stable(self, name):
        return np.array([getattr(op, name) for op, ok in zip(self.points, self.stable, strict=True) if ok])

    @property
    def torque(self):
        """Load torque of the stable points [N m]."""
        return self._stable("load_torque")

    @property
    def speed(self):
        """|speed| of the stable points [rad/s]."""
        return np.abs(self._stable("speed"))

    @property
    def input_power(self):
        return self._stable("input_power")

    @property
    def output_power(self):
        return self._stable("output_power")

    @property
    def efficiency(self):
        return self._stable("efficiency")

    @property
    def no_load_speed(self):
        """|speed| at no load [rad/s]."""
        return float(abs(self.points[0].speed)) if self.points else 0.0

    @property
    def max_power(self):
        """Largest output power on the stable part [W]."""
        p = self.output_power
        return float(p.max()) if p.size else 0.0

    @property
    def peak_efficiency(self):
        """Largest efficiency on the stable part [-]."""
        e = self.efficiency
        return float(e.max()) if e.size else 0.0


def _stop(branch):
    def stop(steps):
        last = steps[-1]
        if branch.motion(last.y) <= 0.0:
            return "zero speed"
        if last.p < 0.0 and max(s.p for s in steps) > 0.0:
            return "back to no load"
        return None

    return stop


def trace(branch, y0, max_steps=150):
    """The curve of ``branch`` (:class:`~.ideal.IdealBranch` or :class:`~.nonideal.NonIdealBranch`) from its
    converged no-load state ``y0``.

    Returns
    -------
    Curve
    """
    cap = branch.friction_torque
    steps, restarts, notes = [], [], []
    y, load = np.asarray(y0, float), 0.0
    while True:
        y_scale, load_scale, r_scale = branch.scales(y)
        part, reason = continuation.arclength(branch.residual, y, load, y_scale, load_scale, r_scale,
                                              max_steps=max_steps, stop=_stop(branch))
        steps += part if not steps else part[1:]
        if reason != "solver failure":
            break
        last = steps[-1].p
        resumed = None
        for k in RESTART_STEPS:
            trial = branch.solve(last + k * cap)
            if trial is not None and branch.motion(trial) > 0.0:
                resumed = (last + k * cap, trial)
                break
        if resumed is None:
            notes.append(f"continuation failed at {last:.4g} N m and no cold start beyond it converged")
            break
        notes.append(f"continuation failed at {last:.4g} N m, resumed by a cold start at {resumed[0]:.4g} N m")
        restarts.append(resumed[0])
        load, y = resumed[0], resumed[1]
    kept = [s for s in steps if branch.motion(s.y) > 0.0 and s.p >= 0.0]
    if reason == "back to no load" and len(kept) > 2 and _rising(branch, kept[0], kept[1], cap):
        # the start's speed rises with the load (unstable: J dΩ/dt = τ(Ω) - τ_load grows any excess): the
        # motor runs at the loop's other no-load end, where the curve is then reported from
        a, b = steps[-2], steps[-1]
        w = a.p / (a.p - b.p)
        far = branch.solve(0.0, (1.0 - w) * a.y + w * b.y)
        if far is not None:
            kept = [continuation.Step(far, 0.0, branch.residual(far, 0.0, False)[3], b.tangent, 0)] + kept[::-1]
            notes.append(f"the start ({branch.motion(steps[0].y):.4g} rad/s) is unstable: its speed rises with the "
                         "load; reported from the loop's other no-load end")
            reason = "back to no load (reported from the stable end)"
    points = tuple(branch.point(s.y, s.p, s.response) for s in kept)
    loads = np.array([s.p for s in kept])
    motion = np.array([branch.motion(s.y) for s in kept])
    if not points:
        return Curve((), np.zeros(0, bool), 0.0, "solver failure", f"continuation: {reason}", cap, ())
    stall_index = int(np.argmax(loads))
    stall = float(loads[stall_index])
    at_rest = reason == "zero speed" and stall_index == len(points) - 1 and len(kept) < len(steps)
    if at_rest:  # the load where the speed reaches zero, between the last two steps
        a, b = steps[len(kept) - 1], steps[len(kept)]
        ma, mb = branch.motion(a.y), branch.motion(b.y)
        stall = float(a.p + (b.p - a.p) * ma / (ma - mb))
    if points[stall_index].stick_fraction < CAPACITY_SLIP:
        end = "friction capacity"
    elif stall_index < len(points) - 1:
        end = "fold"
    elif at_rest:
        end = "zero speed"
    else:
        end = "solver failure"
    index = np.arange(len(points))
    if len(points) > 1:
        # unstable: the speed rises with the load, by more than the march's noise (a fraction UNSTABLE_SLOPE of
        # the no-load speed per μ f r)
        slope = np.gradient(motion) * np.sign(np.gradient(loads)) / np.maximum(np.abs(np.gradient(loads)), 1e-300)
        unstable = slope * cap / motion[0] > UNSTABLE_SLOPE
    else:
        unstable = np.zeros(1, bool)
    stable = ~unstable | (index == 0)
    folds = int(np.sum(np.diff(np.sign(np.diff(loads))) != 0)) if len(points) > 2 else 0
    if reason == "back to no load":  # the loop's far end: another no-load state
        a, b = steps[-2], steps[-1]
        w = a.p / (a.p - b.p)
        notes.append(f"the branch returns to no load at {(1 - w) * branch.motion(a.y) + w * branch.motion(b.y):.4g} "
                     "rad/s")
    detail = "; ".join([f"continuation: {reason}", f"{folds} turning point(s) in the load"] + notes)
    return Curve(points, stable, stall, end, detail, cap, tuple(restarts))


def _rising(branch, a, b, cap):
    """Whether the speed rises with the load from step a to b by more than UNSTABLE_SLOPE."""
    ma, mb = branch.motion(a.y), branch.motion(b.y)
    return (b.p - a.p) > 0.0 and (mb - ma) / (b.p - a.p) * cap / ma > UNSTABLE_SLOPE


def _frequency_residual(branch_at, relative_step=1e-5):
    """fun(y, f) of the no-load states over the drive frequency f [Hz], d/df by a forward difference."""

    def fun(y, frequency, with_jacobian=True):
        res, jac, _, resp = branch_at(frequency).residual(y, 0.0, with_jacobian)
        if not with_jacobian:
            return res, None, None, resp
        df = relative_step * frequency
        shifted = branch_at(frequency + df).residual(y, 0.0, False)[0]
        return res, jac, (shifted - res) / df, resp

    return fun


def no_load_states(branch_at, frequency, max_steps=200):
    """No-load states at the drive ``frequency`` [Hz]: those connected by continuation in frequency to the one
    at FREQUENCY_START × frequency (down to (1 - FREQUENCY_BEYOND) × frequency, each crossing of ``frequency``
    solved there exactly), then the cold start at ``frequency`` itself, distinct ones only.

    ``branch_at(f)`` gives the (ideal) branch object at drive frequency f.

    Returns
    -------
    target : branch object at ``frequency``
    states : list of ndarray
        In the order found (the frequency sweep's first).
    """
    target = branch_at(frequency)
    candidates = []
    f0 = FREQUENCY_START * frequency
    start = branch_at(f0)
    y0 = start.solve(0.0)
    if y0 is not None:
        y_scale, _, r_scale = start.scales(y0)
        low = (1.0 - FREQUENCY_BEYOND) * frequency

        def stop(steps):
            return "below the band" if steps[-1].p < low else None

        steps, _ = continuation.arclength(_frequency_residual(branch_at), y0, f0, y_scale, 0.01 * frequency, r_scale,
                                          direction=-1.0, max_steps=max_steps, stop=stop)
        for a, b in zip(steps[:-1], steps[1:], strict=True):
            if (a.p - frequency) * (b.p - frequency) <= 0.0 and a.p != b.p:
                w = (frequency - a.p) / (b.p - a.p)
                candidates.append(target.solve(0.0, (1.0 - w) * a.y + w * b.y))
    candidates.append(target.solve(0.0))
    states = []
    for y in candidates:
        if y is None or target.motion(y) <= 0.0:
            continue
        if all(abs(target.motion(y) / target.motion(z) - 1.0) > 1e-3 for z in states):
            states.append(y)
    return target, states


def no_load_starts(motor, drive, model="ideal", grid=DEFAULT_GRID):
    """The no-load states of ``motor`` under ``drive`` (a symmetric, ideal-wave drive), as (branch, state) pairs in
    the order :func:`no_load_states` finds them (a driver sweeping down in frequency reaches the first), the
    running ones first: a state whose contact never opens (contact fraction above :data:`LOCKED_CONTACT`:
    the wave is smaller than the polymer's static compression, the rotor at rest) is a locked branch, listed
    last.

    Parameters
    ----------
    model : str
        ``ideal`` (the motor's degenerate pair, :class:`~.ideal.IdealBranch`) or ``nonideal`` (its split and
        rotated pair, :class:`~.nonideal.NonIdealBranch`, each started on an ideal no-load state of the
        degenerate motor and brought to the split by the homotopy of :func:`~.nonideal.solve_path`).
    """
    if model not in ("ideal", "nonideal"):
        raise ValueError(f"model must be 'ideal' or 'nonideal', got {model!r}")
    degenerate = None
    if model == "nonideal":
        degenerate = (np.full(2, motor.stator.lam.mean()), np.full(2, motor.rotor.lam.mean()))
    target, states = no_load_states(IdealBranch(motor, drive, eigenvalues=degenerate).at, drive.frequency)
    points = [target.point(y, 0.0, target.residual(y, 0.0)[3]) for y in states]
    order = sorted(range(len(states)), key=lambda i: points[i].contact_fraction > LOCKED_CONTACT)
    if model == "ideal":
        return [(target, states[i]) for i in order]
    branch = NonIdealBranch(motor, drive, grid)
    out = []
    for i in order:
        sol, _, _ = solve_path(motor, drive, 0.0, grid, start=points[i])
        if sol.converged and branch.motion(sol.x) > 0.0:
            out.append((branch, sol.x))
    return out


def speed_torque_curves(motor, drive, model="ideal", grid=DEFAULT_GRID):
    """Every curve of ``motor`` under ``drive``, one per distinct no-load state (:func:`no_load_starts`, whose
    ``model`` argument this takes).

    Returns
    -------
    list of Curve
        In the order found: the first is the branch a driver reaches; empty when no steady state was found.
    """
    found = []
    for branch, y in no_load_starts(motor, drive, model, grid):
        curve = trace(branch, y)
        same = [c for c in found if abs(c.stall_torque - curve.stall_torque) <= 1e-3 * curve.friction_torque
                and abs(c.no_load_speed / curve.no_load_speed - 1.0) < 1e-3]
        if not same:
            found.append(curve)
    return found
