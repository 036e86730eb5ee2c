"""Error of the operating-point map against the full model on a held-out grid.

The comparison (held-out points, error measures, rated values) is :mod:`twm_model.reports.opmap_check`; this
script prints it, apart for the pure traveling wave (the motor's normal operation: ρ ≈ 0.002 at 90°) and
with a standing part (phase control, one phase off). Ends with one JSON line. Target: <= 2 % of rated speed
and torque.
"""

import argparse
import json
import os

import numpy as np

from twm_model.reports.opmap_check import evaluate


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--preset", default="usr60")
    parser.add_argument("--rotor", default=None)
    parser.add_argument("--points", type=int, default=24)
    args = parser.parse_args(argv)
    os.environ.setdefault("OMP_NUM_THREADS", "1")
    rows, rated_torque, rated_speed = evaluate(args.preset, args.rotor, args.points, np.random.default_rng(7))
    print(f"{args.preset}: rated torque {rated_torque * 100:.1f} N cm, rated speed {rated_speed * 60 / 2 / np.pi:.0f} rpm")
    print("   f [kHz]  T [C]   A [m kg^0.5]  rho   errors [% rated]: torque at fixed speed, torque-speed curve,"
          " no-load speed")
    for f, t, a, rho, te, ce, se in rows:
        print(f"  {f / 1e3:7.2f} {t - 273.15:6.1f} {a:12.3e} {rho:5.2f} {100 * te:12.2f} {100 * ce:12.2f}"
              f" {100 * se:12.2f}")
    figures = {"preset": args.preset, "rotor": args.rotor, "points": len(rows)}
    # the motor runs with a nearly pure traveling wave (rho ~ 0.002 at 90 degrees); a standing part only
    # under phase control or with one phase off
    for label, keep in (("traveling", lambda r: r[3] == 0.0), ("standing", lambda r: r[3] > 0.0)):
        torque = [r[4] for r in rows if keep(r)]
        curve = [r[5] for r in rows if keep(r)]
        speed = [r[6] for r in rows if keep(r) and np.isfinite(r[6])]
        figures[f"{label}_worst_torque_pct"] = round(100 * max(torque), 2)
        figures[f"{label}_median_torque_pct"] = round(100 * float(np.median(torque)), 2)
        figures[f"{label}_worst_curve_pct"] = round(100 * max(curve), 2)
        figures[f"{label}_median_curve_pct"] = round(100 * float(np.median(curve)), 2)
        figures[f"{label}_worst_speed_pct"] = round(100 * max(speed), 2) if speed else None
        figures[f"{label}_median_speed_pct"] = round(100 * float(np.median(speed)), 2) if speed else None
        print(f"{label} wave (rho {'= 0' if label == 'traveling' else '> 0'}): worst/median torque error "
              f"{figures[f'{label}_worst_torque_pct']}/{figures[f'{label}_median_torque_pct']} % rated, "
              f"torque-speed curve {figures[f'{label}_worst_curve_pct']}/{figures[f'{label}_median_curve_pct']} %, "
              f"no-load speed {figures[f'{label}_worst_speed_pct']}/{figures[f'{label}_median_speed_pct']} % rated")
    print(json.dumps(figures))


if __name__ == "__main__":
    main()
