"""Validation against the thesis's measurements (Table 4.1) and its qualitative findings (5.4-5.6).

``twm validate`` computes, for every row of Table 4.1 at its voltage and drive frequency, the predicted
speed-torque curve of the ideal-wave model and, for the in-house motors (whose stators split their modes),
of the non-ideal model with the measured Δf, and writes predicted against measured no-load speed, stall
torque, maximum output power and peak efficiency as Markdown and CSV, a PNG per motor and a Figure 5.13-style
loss breakdown. Measured performance is only compared with, never used to choose a model input.
"""

import argparse
import csv
import sys
from pathlib import Path

import numpy as np

from ..physics.drive import Drive
from ..physics.reference_data import reference_rows
from ..physics.steady_state import curves
from ..physics.steady_state import ideal as steady_state
from ..physics.structure.motor import build_motor

RPM = 60.0 / (2.0 * np.pi)
NCM = 100.0
#: Targets of the issue for the in-house motors (relative for speed/torque/power, points for efficiency).
TARGETS = {"no_load_speed": 0.15, "stall_torque": 0.15, "max_power": 0.20, "peak_efficiency": 4.0}
IN_HOUSE = ("mock_shinsei", "one_sided", "two_sided")


def table_4_1():
    """Rows of Table 4.1 with numeric fields (rotor key as in the presets)."""
    rows = []
    for r in reference_rows("table_4_1_measured_performance.csv"):
        rows.append({
            "motor": r["motor"], "rotor": r["rotor_lip_in"], "voltage": float(r["drive_voltage_vp"]),
            "frequency": 1e3 * float(r["drive_freq_khz"]), "stall_torque": float(r["stall_torque_ncm"]) / NCM,
            "no_load_speed": float(r["no_load_speed_rpm"]) / RPM, "max_power": float(r["max_power_w"]),
            "peak_efficiency": float(r["peak_eff_pct"]) / 100.0,
        })
    return rows


def ideal_curve(motor, drive):
    """Ideal-wave curve (physics core Ib): the branch a driver reaches (steady_state.curves)."""
    return curves.speed_torque_curves(motor, drive, "ideal")[0]


def nonideal_curve(motor, drive):
    """Non-ideal curve (physics core II) of a motor built with ``ideal=False``."""
    return curves.speed_torque_curves(motor, drive, "nonideal")[0]


def validate_row(row, with_nonideal=True):
    """Curves of one Table 4.1 row: {"ideal": Curve, "nonideal": Curve or None}."""
    drive = Drive.symmetric(row["voltage"], row["frequency"])
    motor = build_motor(row["motor"], rotor=row["rotor"], drive_voltage=row["voltage"])
    out = {"ideal": ideal_curve(motor, drive), "nonideal": None}
    if with_nonideal and row["motor"] in IN_HOUSE:
        split = build_motor(row["motor"], rotor=row["rotor"], drive_voltage=row["voltage"], ideal=False)
        out["nonideal"] = nonideal_curve(split, drive)
    return out


def errors(row, curve):
    """Prediction errors: relative for speed, torque and power, points for efficiency."""
    return {
        "no_load_speed": curve.no_load_speed / row["no_load_speed"] - 1.0,
        "stall_torque": curve.stall_torque / row["stall_torque"] - 1.0,
        "max_power": curve.max_power / row["max_power"] - 1.0,
        "peak_efficiency": 100.0 * (curve.peak_efficiency - row["peak_efficiency"]),
    }


def within_targets(errs):
    return {k: abs(v) <= TARGETS[k] for k, v in errs.items()}


# ------------------------------------------------------------------------------------------------------
# qualitative findings of the thesis


def check_rotor_trend(voltage=150.0, frequency=31.2e3, rotors=("0.150", "0.160", "0.170", "0.180")):
    """4.3 / 5.5.3: with a thicker rotor lip, speed falls and the torque range grows (one-sided motor)."""
    drive = Drive.symmetric(voltage, frequency)
    curves = [ideal_curve(build_motor("one_sided", rotor=r, drive_voltage=voltage), drive) for r in rotors]
    speeds = [c.no_load_speed for c in curves]
    stalls = [c.stall_torque for c in curves]
    ok = bool(np.all(np.diff(speeds) < 0) and np.all(np.diff(stalls) > 0))
    detail = ", ".join(f"{r}\": {s * RPM:.0f} rpm / {t * NCM:.0f} N cm"
                       for r, s, t in zip(rotors, speeds, stalls, strict=True))
    return ok, detail


def check_two_sided_torque(voltage=175.0):
    """5.5.4: the two-sided motor predicts about twice the one-sided stall torque (0.170" rotors)."""
    one = ideal_curve(build_motor("one_sided", rotor="0.170", drive_voltage=voltage),
                      Drive.symmetric(voltage, 31.2e3))
    two = ideal_curve(build_motor("two_sided", rotor="0.170", drive_voltage=voltage),
                      Drive.symmetric(voltage, 32.0e3))
    ratio = two.stall_torque / one.stall_torque
    return bool(1.6 <= ratio <= 2.4), f"two-sided / one-sided stall torque = {ratio:.2f}"


def check_stick_slip(voltage=150.0, frequency=31.2e3):
    """5.4: at no load most of the contact sticks, near stall it slips (one-sided, 0.170")."""
    curve = ideal_curve(build_motor("one_sided", rotor="0.170", drive_voltage=voltage),
                        Drive.symmetric(voltage, frequency))
    first, last = curve.points[0].stick_fraction, curve.points[-1].stick_fraction
    return bool(first > 0.5 and last < first), f"stick fraction {first:.2f} at no load, {last:.2f} at stall"


def check_friction_loss(voltage=150.0, frequency=31.6e3):
    """5.6: friction loss grows with torque and is about half of P_in at stall (one-sided 0.170", 31.6 kHz)."""
    curve = ideal_curve(build_motor("one_sided", rotor="0.170", drive_voltage=voltage),
                        Drive.symmetric(voltage, frequency))
    friction = np.array([op.losses.friction for op in curve.points])
    share = friction[-1] / curve.input_power[-1]
    grows = bool(np.all(np.diff(friction) > -1e-3 * friction.max()))
    return bool(grows and 0.3 <= share <= 0.7), f"friction {friction[0]:.2f} W at no load, {share:.0%} of P_in at stall"


def check_rotor_amplitude(voltage=150.0, frequency=31.2e3):
    """5.4: the rotor vibrates at roughly half the stator amplitude (one-sided 0.170")."""
    op = steady_state.operating_point(build_motor("one_sided", rotor="0.170", drive_voltage=voltage),
                                      Drive.symmetric(voltage, frequency))
    ratio = op.rotor_amplitude / op.stator_amplitude
    return bool(0.3 <= ratio <= 0.7), f"rotor/stator amplitude = {ratio:.2f}"


CHECKS = {
    "speed falls and torque range grows with rotor lip height": check_rotor_trend,
    "two-sided stall torque about twice the one-sided": check_two_sided_torque,
    "contact sticks at no load and slips near stall": check_stick_slip,
    "friction loss grows with torque, about half of P_in at stall": check_friction_loss,
    "rotor vibrates at about half the stator amplitude": check_rotor_amplitude,
}


# ------------------------------------------------------------------------------------------------------
# reports


def _fmt_row(row, curve, label):
    e = errors(row, curve)
    ok = within_targets(e)
    cells = [
        (curve.no_load_speed * RPM, row["no_load_speed"] * RPM, f"{e['no_load_speed']:+.0%}", "no_load_speed", 0),
        (curve.stall_torque * NCM, row["stall_torque"] * NCM, f"{e['stall_torque']:+.0%}", "stall_torque", 0),
        (curve.max_power, row["max_power"], f"{e['max_power']:+.0%}", "max_power", 1),
        (100 * curve.peak_efficiency, 100 * row["peak_efficiency"], f"{e['peak_efficiency']:+.0f} pt", "peak_efficiency",
         0),
    ]
    text = [f"{p:.{d}f} / {m:.{d}f} ({err}){'' if ok[k] else ' ✗'}" for p, m, err, k, d in cells]
    return (f"| {row['motor']} | {row['rotor']} | {row['voltage']:.0f} | {row['frequency'] / 1e3:.1f} | {label} | "
            + " | ".join(text) + " |")


def write_reports(results, checks, out_dir):
    """Markdown, CSV and PNGs of a validation run into ``out_dir``."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    lines = ["# Validation against Table 4.1 (predicted / measured)", "",
             "Each cell is predicted / measured (error). Targets for the in-house motors: no-load speed and stall "
             "torque ±15 %, max power ±20 %, peak efficiency ±4 points; ✗ marks a miss. Stall torque is the largest "
             "load with a steady state of positive speed. The authentic USR60 uses NEPEC N-61 constants (Table 3.6, "
             "lower confidence) and is not among the thesis's own simulations.", "",
             "| motor | rotor (in) | V_p | f (kHz) | model | no-load speed (rpm) | stall torque (N cm) | max power (W) | "
             "peak efficiency (%) |", "|---|---|---|---|---|---|---|---|---|"]
    header = ["motor", "rotor", "voltage_vp", "frequency_khz", "model", "no_load_speed_rpm", "measured_no_load_speed_rpm",
              "stall_torque_ncm", "measured_stall_torque_ncm", "max_power_w", "measured_max_power_w",
              "peak_efficiency_pct", "measured_peak_efficiency_pct", "curve_end"]
    table = []
    for row, row_curves in results:
        for label in ("ideal", "nonideal"):
            curve = row_curves[label]
            if curve is None:
                continue
            lines.append(_fmt_row(row, curve, label.replace("nonideal", "non-ideal")))
            table.append([row["motor"], row["rotor"], row["voltage"], row["frequency"] / 1e3, label,
                          round(curve.no_load_speed * RPM, 2), round(row["no_load_speed"] * RPM, 2),
                          round(curve.stall_torque * NCM, 2), round(row["stall_torque"] * NCM, 2),
                          round(curve.max_power, 3), row["max_power"], round(100 * curve.peak_efficiency, 2),
                          round(100 * row["peak_efficiency"], 2), curve.end])
    in_house = [(row, c["ideal"]) for row, c in results if row["motor"] in IN_HOUSE]
    if in_house:
        hits = {k: sum(within_targets(errors(r, c))[k] for r, c in in_house) for k in TARGETS}
        lines += ["", f"In-house rows within target (ideal model, {len(in_house)} rows): "
                  + ", ".join(f"{k.replace('_', ' ')} {v}/{len(in_house)}" for k, v in hits.items()) + "."]
    lines += ["", "## Qualitative findings of the thesis", "", "| finding | holds | model |", "|---|---|---|"]
    lines += [f"| {name} | {'yes' if ok else 'no'} | {detail} |" for name, (ok, detail) in checks.items()]
    (out_dir / "validation.md").write_text("\n".join(lines) + "\n")
    with open(out_dir / "validation.csv", "w", newline="") as fh:
        writer = csv.writer(fh)
        writer.writerow(header)
        writer.writerows(table)
    _plot_motors(results, out_dir)


def _plot_motors(results, out_dir):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    for motor in dict.fromkeys(row["motor"] for row, _ in results):
        rows = [(r, c) for r, c in results if r["motor"] == motor]
        fig, axes = plt.subplots(1, 3, figsize=(15, 4.5))
        for k, (row, row_curves) in enumerate(rows):
            color = f"C{k}"
            label = f"{row['rotor']}\" {row['voltage']:.0f} V {row['frequency'] / 1e3:.1f} kHz"
            for name, style in (("ideal", "-"), ("nonideal", "--")):
                c = row_curves[name]
                if c is None:
                    continue
                tag = label if name == "ideal" else None
                axes[0].plot(c.torque * NCM, c.speed * RPM, style, color=color, label=tag)
                axes[1].plot(c.torque * NCM, c.input_power, style, color=color)
                axes[2].plot(c.torque * NCM, 100 * c.efficiency, style, color=color)
            axes[0].plot([0], [row["no_load_speed"] * RPM], "o", color=color)
            axes[0].plot([row["stall_torque"] * NCM], [0], "x", color=color, ms=9)
            axes[2].plot([row["stall_torque"] * NCM * 0.66], [100 * row["peak_efficiency"]], "*", color=color, ms=10)
        axes[0].set(xlabel="torque (N cm)", ylabel="speed (rpm)", title=f"{motor}: speed")
        axes[1].set(xlabel="torque (N cm)", ylabel="input power (W)", title="input power")
        axes[2].set(xlabel="torque (N cm)", ylabel="efficiency (%)", title="efficiency")
        axes[0].legend(fontsize=7, title="solid: ideal, dashed: non-ideal; o/x/*: measured", title_fontsize=7)
        for ax in axes:
            ax.grid(alpha=0.3)
        fig.tight_layout()
        fig.savefig(out_dir / f"{motor}.png", dpi=110)
        plt.close(fig)


def loss_breakdown(out_path, voltage=150.0, frequency=31.6e3):
    """Figure 5.13: contributions to the input power vs torque, absolute and stacked (one-sided 0.170")."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    curve = ideal_curve(build_motor("one_sided", rotor="0.170", drive_voltage=voltage),
                        Drive.symmetric(voltage, frequency))
    names = ("dielectric", "piezoelectric", "stator", "rotor", "polymer_normal", "polymer_shear", "friction")
    data = {n: np.array([getattr(op.losses, n) for op in curve.points]) for n in names}
    data["output"] = curve.output_power
    torque = curve.torque * NCM
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(12, 4.5))
    for n, v in data.items():
        ax1.plot(torque, v, label=n.replace("_", " "))
    bottom = np.zeros_like(torque)
    for n, v in data.items():
        ax2.fill_between(torque, bottom, bottom + v, label=n.replace("_", " "), alpha=0.8)
        bottom = bottom + v
    ax2.plot(torque, curve.input_power, "k--", label="input power")
    ax1.set(xlabel="torque (N cm)", ylabel="power (W)", title="(a) absolute")
    ax2.set(xlabel="torque (N cm)", ylabel="power (W)", title="(b) stacked")
    ax1.legend(fontsize=8)
    ax2.legend(fontsize=8)
    fig.suptitle(f"Contributions to the input power: one-sided motor, 0.170\" rotor, {frequency / 1e3:.1f} kHz, "
                 f"{voltage:.0f} V_p, ideal wave (Figure 5.13)")
    fig.tight_layout()
    fig.savefig(out_path, dpi=110)
    plt.close(fig)
    return curve


def run(out_dir, with_nonideal=True, motors=None, progress=True):
    """Run the whole validation and write its reports; returns (results, checks)."""
    from tqdm import tqdm

    rows = [r for r in table_4_1() if motors is None or r["motor"] in motors]
    results = []
    bar = tqdm(rows + list(CHECKS), desc="validate", unit="step", disable=not progress)
    for row in rows:
        bar.set_postfix_str(f"{row['motor']} {row['rotor']} {row['voltage']:.0f} V")
        results.append((row, validate_row(row, with_nonideal)))
        bar.update()
    checks = {}
    for name, check in CHECKS.items():
        bar.set_postfix_str(name[:30])
        checks[name] = check()
        bar.update()
    bar.close()
    write_reports(results, checks, out_dir)
    loss_breakdown(Path(out_dir) / "loss_breakdown.png")
    return results, checks


def add_arguments(parser):
    """Arguments of ``twm validate``."""
    parser.add_argument("--out", default="docs/validation", help="output directory (default: docs/validation)")
    parser.add_argument("--ideal-only", action="store_true", help="skip the non-ideal predictions")
    parser.add_argument("--motor", action="append", choices=["usr60", *IN_HOUSE],
                        help="only these motors (repeatable)")


def run_from_args(args):
    """Run ``twm validate`` with parsed arguments; returns the exit status."""
    run(args.out, with_nonideal=not args.ideal_only, motors=args.motor)
    print(f"wrote {args.out}/validation.md, validation.csv, <motor>.png, loss_breakdown.png")
    return 0


def main(argv=None):
    """``python -m twm_model.reports.validation``: same as ``twm validate``."""
    parser = argparse.ArgumentParser(prog="twm validate", description=__doc__.splitlines()[0])
    add_arguments(parser)
    return run_from_args(parser.parse_args(argv))


if __name__ == "__main__":
    sys.exit(main())
