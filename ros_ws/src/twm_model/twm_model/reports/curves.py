"""Speed-torque curves of a motor preset to PNG and CSV (``twm curves``)."""

import argparse
import csv
import sys
from pathlib import Path

import numpy as np

from ..physics.drive import Drive
from ..physics.steady_state import curves as steady_curves
from ..physics.structure.motor import build_motor
from ..physics.structure.presets import PresetError, load_preset
from .validation import NCM, RPM


def compute(preset, rotor, voltage, frequencies, nonideal=False):
    """Curves {frequency [Hz]: steady_state.curves.Curve} at drive amplitude ``voltage`` [V peak]: the branch a
    driver reaches."""
    motor = build_motor(preset, rotor=rotor, drive_voltage=voltage, ideal=not nonideal)
    model = "nonideal" if nonideal else "ideal"
    return {f: steady_curves.speed_torque_curves(motor, Drive.symmetric(voltage, f), model)[0] for f in frequencies}


def write(curves, title, out_prefix):
    """``<out_prefix>.csv`` (one row per point) and ``<out_prefix>.png`` (speed, P_in, efficiency vs torque)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    out_prefix = Path(out_prefix)
    out_prefix.parent.mkdir(parents=True, exist_ok=True)
    with open(f"{out_prefix}.csv", "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["frequency_hz", "torque_nm", "speed_rad_s", "speed_rpm", "input_power_w", "output_power_w",
                    "efficiency", "stator_amplitude_m", "stick_fraction", "stable", "curve_end"])
        for f, c in curves.items():
            for op, stable in zip(c.points, c.stable, strict=True):
                w.writerow([f, op.load_torque, abs(op.speed), abs(op.speed) * RPM, op.input_power, op.output_power,
                            op.efficiency, op.stator_amplitude, op.stick_fraction, int(stable), c.end])
    fig, axes = plt.subplots(1, 3, figsize=(15, 4.5))
    for f, c in curves.items():
        axes[0].plot(c.torque * NCM, c.speed * RPM,
                     label=f"{f / 1e3:.2f} kHz (stall {c.stall_torque * NCM:.0f} N cm, {c.end})")
        axes[1].plot(c.torque * NCM, c.input_power)
        axes[2].plot(c.torque * NCM, 100 * c.efficiency)
    for ax, (ylabel, name) in zip(axes, (("speed (rpm)", "speed"), ("input power (W)", "input power"),
                                         ("efficiency (%)", "efficiency")), strict=True):
        ax.set(xlabel="torque (N cm)", ylabel=ylabel, title=name)
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=8)
    fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(f"{out_prefix}.png", dpi=110)
    plt.close(fig)


def add_arguments(parser):
    parser.add_argument("preset", help="preset name (usr60, mock_shinsei, one_sided, two_sided) or YAML path")
    parser.add_argument("--rotor", help="rotor key of the preset's array (default: the preset's selection)")
    parser.add_argument("--voltage", type=float, default=150.0, help="drive amplitude [V peak] (default 150)")
    parser.add_argument("--frequency", type=float, action="append",
                        help="drive frequency [kHz], repeatable (default: four across the lower band)")
    parser.add_argument("--nonideal", action="store_true", help="with the preset's mode split and rotation")
    parser.add_argument("--out", default="runs/curves", help="output prefix (default runs/curves/<preset>)")


def run_from_args(args):
    try:
        preset = load_preset(args.preset, args.rotor)
    except (PresetError, FileNotFoundError, OSError) as exc:
        print(f"twm curves: {exc}", file=sys.stderr)
        return 2
    if not 0.0 < args.voltage <= 400.0:
        print("twm curves: --voltage must be in (0, 400] V", file=sys.stderr)
        return 2
    if args.frequency:
        freqs = [1e3 * f for f in args.frequency]
    else:
        lo = preset.stator_modal.f_ideal
        freqs = list(lo * np.array([1.03, 1.045, 1.06, 1.075]))
    band = preset.drive_band
    bad = [f for f in freqs if not band[0] <= f <= band[1]]
    if bad:
        print(f"twm curves: frequencies {[round(f / 1e3, 3) for f in bad]} kHz outside the preset's band "
              f"{band[0] / 1e3:.1f}-{band[1] / 1e3:.1f} kHz", file=sys.stderr)
        return 2
    curves = compute(args.preset, preset.rotor.key, args.voltage, freqs, args.nonideal)
    prefix = Path(args.out) / f"{preset.name}-{preset.rotor.key}-{args.voltage:.0f}V"
    kind = "non-ideal" if args.nonideal else "ideal"
    write(curves, f"{preset.name}, rotor {preset.rotor.key}, {args.voltage:.0f} V_p, {kind} wave", prefix)
    print(f"wrote {prefix}.png and {prefix}.csv")
    return 0


def main(argv=None):
    parser = argparse.ArgumentParser(prog="twm curves", description=__doc__.splitlines()[0])
    add_arguments(parser)
    return run_from_args(parser.parse_args(argv))


if __name__ == "__main__":
    sys.exit(main())
