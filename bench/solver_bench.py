"""Benchmark of the ideal-wave steady-state solver (physics core Ib).

Prints the time per steady-state point cold (from the uncoupled response) and warm (from a neighbouring
operating point), per residual-plus-Jacobian evaluation, and per 40-point speed-torque curve, as medians
of many repetitions on one core, and ends with one JSON line of the figures. The curve is the arclength
continuation of steady_state.curves from its no-load state to its end.
Target: <= 20 ms cold, <= 2 ms warm. The thesis took 30 s per point (1 GHz PC, MATLAB).
"""

import json
import os
import statistics
import time

os.environ.setdefault("OMP_NUM_THREADS", "1")


from twm_model.physics.drive import Drive  # noqa: E402
from twm_model.physics.steady_state import curves, ideal_solver  # noqa: E402
from twm_model.physics.steady_state import ideal as steady_state  # noqa: E402
from twm_model.physics.structure.motor import build_motor  # noqa: E402


def median_ms(func, repeat):
    times = []
    for _ in range(repeat):
        t = time.perf_counter()
        func()
        times.append(time.perf_counter() - t)
    return 1e3 * statistics.median(times)


def main():
    motor = build_motor("usr60", rotor="0.125", drive_voltage=150.0)
    drive = Drive.symmetric(150.0, 40.8e3)
    steady_state.operating_point(motor, drive, 0.1)  # compile and warm the caches
    ref = steady_state.operating_point(motor, drive, 0.25)
    near = steady_state.operating_point(motor, drive, 0.25 + 0.5 / 39)
    cold = median_ms(lambda: steady_state.operating_point(motor, drive, 0.25), 30)
    warm = median_ms(lambda: steady_state.operating_point(motor, drive, 0.25 + 0.5 / 39, warm=ref), 100)
    problem, _, _ = steady_state.ideal_problem(motor, drive, 0.25)
    y = ideal_solver.state_vector(ref.solution)
    evaluation = median_ms(lambda: ideal_solver.residual(problem, y), 300)
    branch = steady_state.IdealBranch(motor, drive)
    start = ideal_solver.state_vector(steady_state.operating_point(motor, drive, 0.0).solution)
    n_points = len(curves.trace(branch, start).points)
    curve = median_ms(lambda: curves.trace(branch, start), 10)
    iterations = near.iterations
    figures = {"cold_ms": round(cold, 3), "warm_ms": round(warm, 3), "residual_jacobian_ms": round(evaluation, 3),
               "curve_ms": round(curve, 1), "curve_points": n_points, "warm_iterations": iterations,
               "thesis_ms_per_point": 30000.0, "speedup_vs_thesis_cold": round(30000.0 / cold)}
    print("usr60 0.125\" rotor, 150 V_p, 40.8 kHz, one core:")
    print(f"  cold point (uncoupled start)          {cold:8.3f} ms   (target <= 20 ms)")
    print(f"  warm point (neighbouring torque)      {warm:8.3f} ms   (target <= 2 ms; {iterations} Newton steps)")
    print(f"  residual + Jacobian evaluation        {evaluation:8.3f} ms")
    print(f"  speed-torque curve ({n_points} points)      {curve:8.1f} ms")
    print(json.dumps(figures))


if __name__ == "__main__":
    main()
