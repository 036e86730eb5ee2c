"""Benchmark of the non-ideal (multi-harmonic) steady-state solver (physics core II).

Mock Shinsei with its measured mode split (Δf = 178 Hz) and mode rotation, 0.125" rotor, 150 V_p, 41.9 kHz,
odd harmonics 1, 3, 5, 50 points per wavelength, 250 steps per period (the thesis's discretisation, 5.1.3).
Prints the time per point cold (continuation from the ideal solution) and warm (from a neighbouring torque,
reusing its Jacobian), per residual and per residual-plus-Jacobian evaluation, as medians on one core, and
ends with one JSON line. Target: <= 50 ms warm. The thesis took ~30 minutes per point.
"""

import json
import os
import statistics
import time

os.environ.setdefault("OMP_NUM_THREADS", "1")

from twm_model.physics.contact.nonideal_wave import WaveGrid  # noqa: E402
from twm_model.physics.drive import Drive  # noqa: E402
from twm_model.physics.steady_state import nonideal, nonideal_solver  # noqa: E402
from twm_model.physics.structure.motor import build_motor  # noqa: E402


def median_ms(func, repeat):
    times = []
    for _ in range(repeat):
        t = time.perf_counter()
        func()
        times.append(time.perf_counter() - t)
    return 1e3 * statistics.median(times)


def main():
    motor = build_motor("mock_shinsei", rotor="0.125", drive_voltage=150.0, ideal=False)
    drive = Drive.symmetric(150.0, 41.9e3)
    grid = WaveGrid((1, 3, 5), 50, 250)
    ref = nonideal.operating_point(motor, drive, 0.2, grid)  # also compiles
    cold = median_ms(lambda: nonideal.operating_point(motor, drive, 0.2, grid), 7)
    warm = median_ms(lambda: nonideal.operating_point(motor, drive, 0.21, grid, warm=ref), 21)
    prob = nonideal.problem(motor, drive, 0.2, grid)
    x = ref.solution.x
    res = median_ms(lambda: nonideal_solver.residual(prob, x, jacobian=False), 21)
    jac = median_ms(lambda: nonideal_solver.residual(prob, x), 11)
    near = nonideal.operating_point(motor, drive, 0.21, grid, warm=ref)
    figures = {"cold_ms": round(cold, 1), "warm_ms": round(warm, 1), "residual_ms": round(res, 2),
               "residual_jacobian_ms": round(jac, 2), "warm_iterations": near.iterations,
               "warm_jacobian_evaluations": near.solution.jacobian_evaluations, "unknowns": grid.n_dof,
               "thesis_ms_per_point": 1.8e6}
    print("mock Shinsei, dF = 178 Hz, 0.125\" rotor, 150 V_p, 41.9 kHz, orders 1,3,5, one core:")
    print(f"  cold point (from the ideal solution)   {cold:8.1f} ms")
    print(f"  warm point (neighbouring torque)       {warm:8.1f} ms   (target <= 50 ms; {near.iterations} "
          f"Broyden steps, {near.solution.jacobian_evaluations} Jacobians)")
    print(f"  residual evaluation                    {res:8.2f} ms")
    print(f"  residual + Jacobian ({grid.n_dof} unknowns)       {jac:8.2f} ms")
    print(json.dumps(figures))


if __name__ == "__main__":
    main()
