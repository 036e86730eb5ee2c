"""Validation against the thesis's measurements (Table 4.1) in two tracks, and its qualitative findings.

``twm validate`` predicts, for every row of Table 4.1 at its voltage and drive frequency (and at f ± 1 %, the
band beside each prediction), the speed-torque curves of the ideal-wave model and, for the in-house motors
(whose stators split their modes), of the non-ideal model, in two geometry tracks (structure.presets):

* ``a_priori``: no performance data used (every dimension from Table 5.4, Table 3.4 and judgement);
* ``calibrated`` (the default for emulation): per stator family one geometric scalar set from one designated
  row's no-load speed (reports.calibration); every other row is held out.

It writes predicted against measured no-load speed, stall torque, maximum output power and peak efficiency
(Markdown, CSV), a PNG per motor and track, the stator admittance against Table 3.4 with a |Y|(f) plot per
stator, a Figure 5.13-style loss breakdown, and the sensitivity of the performance to every dimension the
thesis does not give. Measured performance is only compared with, except the calibrated track's one
designated row per family.
"""

import argparse
import csv
import sys
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..physics.drive import Drive
from ..physics.reference_data import reference_rows
from ..physics.steady_state import curves
from ..physics.steady_state import ideal as steady_state
from ..physics.structure.motor import build_motor
from ..physics.structure.presets import load_preset
from . import sensitivity, table_3_4
from .calibration import FAMILIES

RPM = 60.0 / (2.0 * np.pi)
NCM = 100.0
METRICS = ("no_load_speed", "stall_torque", "max_power", "peak_efficiency")
#: Targets of the held-out rows of the calibrated track: relative for speed, torque and power, points for
#: efficiency.
TARGETS = {"no_load_speed": 0.15, "stall_torque": 0.20, "max_power": 0.25, "peak_efficiency": 5.0}
TRACKS = ("a_priori", "calibrated")
IN_HOUSE = ("mock_shinsei", "one_sided", "two_sided")
BAND = 0.01
#: Figure 5.13: the one-sided motor, 0.170 in rotor, 150 V_p, 31.6 kHz, ideal wave.
FIGURE_5_13 = ("one_sided", "0.170", 150.0, 31.6e3)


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


def primary_model(motor):
    """The model the targets use: non-ideal for the split in-house stators, ideal for the USR60 (degenerate)."""
    return "nonideal" if motor in IN_HOUSE else "ideal"


def is_calibration_row(row):
    """Whether ``row`` is a family's designated calibration row (reports.calibration)."""
    return any((row["motor"], row["rotor"], row["voltage"]) == f.row[:3] for f in FAMILIES)


def role(row, track):
    """``calibration`` for the calibrated track's designated rows, else ``held_out``."""
    return "calibration" if track == "calibrated" and is_calibration_row(row) else "held_out"


@dataclass
class Prediction:
    """The curves of one row, track and model: every branch at the row's frequency (the first is the one a
    driver reaches) and the first branch at f × (1 ± BAND)."""

    row: dict
    track: str
    model: str
    branches: list
    band: dict = field(default_factory=dict)

    @property
    def curve(self):
        return self.branches[0] if self.branches else None

    def metric(self, name, curve=None):
        c = self.curve if curve is None else curve
        return None if c is None else getattr(c, name)

    def band_range(self, name):
        values = [self.metric(name)] + [self.metric(name, c) for c in self.band.values() if c is not None]
        values = [v for v in values if v is not None]
        return (min(values), max(values)) if values else (None, None)


def predict(row, track, model, band=True):
    """The :class:`Prediction` of one Table 4.1 row on one track with one model."""
    preset = load_preset(row["motor"], row["rotor"], track=track)
    motor = build_motor(preset, drive_voltage=row["voltage"], ideal=model == "ideal")

    def at(f):
        return curves.speed_torque_curves(motor, Drive.symmetric(row["voltage"], f), model)

    out = Prediction(row, track, model, at(row["frequency"]))
    if band:
        for factor in (1.0 - BAND, 1.0 + BAND):
            found = at(factor * row["frequency"])
            out.band[factor] = found[0] if found else None
    return out


def errors(row, curve):
    """Prediction errors: relative for speed, torque and power, points for efficiency."""
    if curve is None:
        return dict.fromkeys(METRICS, np.nan)
    return {
        "no_load_speed": curve.no_load_speed / row["no_load_speed"] - 1.0,
        "stall_torque": curve.stall_torque / row["stall_torque"] - 1.0,
        "max_power": curve.max_power / row["max_power"] - 1.0,
        "peak_efficiency": 100.0 * (curve.peak_efficiency - row["peak_efficiency"]),
    }


def within_targets(errs):
    return {k: bool(abs(v) <= TARGETS[k]) for k, v in errs.items()}


# ------------------------------------------------------------------------------------------------------
# trends and the thesis's qualitative findings

#: Rotor-thickness trends measured in Table 4.1: one-sided 0.150 -> 0.180 in at 150 V_p, two-sided 0.170 ->
#: 0.190 in at 175 V_p (speed falls, the torque range grows).
TRENDS = {"one_sided": ("0.150", "0.160", "0.170", "0.180"), "two_sided": ("0.170", "0.180", "0.190")}


def trends(predictions, track):
    """Per trend and consecutive rotor pair: measured and predicted changes of no-load speed and stall torque, and
    whether their signs agree (a measured change of zero has no sign to get wrong)."""
    out = []
    for motor, rotors in TRENDS.items():
        volt = 150.0 if motor == "one_sided" else 175.0
        preds = {p.row["rotor"]: p for p in predictions if p.track == track and p.row["motor"] == motor
                 and p.row["voltage"] == volt and p.model == primary_model(motor)}
        for a, b in zip(rotors[:-1], rotors[1:], strict=True):
            if a not in preds or b not in preds:
                continue
            pa, pb = preds[a], preds[b]
            for metric in ("no_load_speed", "stall_torque"):
                measured = pb.row[metric] - pa.row[metric]
                predicted = pb.metric(metric) - pa.metric(metric) if pa.curve and pb.curve else np.nan
                ok = measured == 0.0 or (np.isfinite(predicted) and np.sign(predicted) == np.sign(measured))
                out.append((motor, a, b, metric, measured, predicted, bool(ok)))
    return out


def check_stick_slip(track="calibrated"):
    """5.4: at no load most of the contact sticks, near stall it slips (one-sided, 0.170", 150 V, 31.2 kHz)."""
    motor = build_motor(load_preset("one_sided", "0.170", track=track), drive_voltage=150.0)
    c = curves.speed_torque_curves(motor, Drive.symmetric(150.0, 31.2e3))[0]
    first, last = c.points[0].stick_fraction, c.points[-1].stick_fraction
    return bool(first > 0.5 and last < first), f"stick fraction {first:.2f} at no load, {last:.2f} at the end"


def check_two_sided_torque(track="calibrated"):
    """5.5.4: the two-sided motor predicts about twice the one-sided stall torque (0.170" rotors, 175 V)."""
    one = curves.speed_torque_curves(build_motor(load_preset("one_sided", "0.170", track=track),
                                                 drive_voltage=175.0), Drive.symmetric(175.0, 31.2e3))[0]
    two = curves.speed_torque_curves(build_motor(load_preset("two_sided", "0.170", track=track),
                                                 drive_voltage=175.0), Drive.symmetric(175.0, 32.0e3))[0]
    ratio = two.stall_torque / one.stall_torque
    return bool(1.6 <= ratio <= 2.4), f"two-sided / one-sided stall torque = {ratio:.2f} ({two.end} / {one.end})"


def check_rotor_amplitude(track="calibrated"):
    """5.4: the rotor vibrates at roughly half the stator amplitude (one-sided 0.170", no load)."""
    op = steady_state.operating_point(build_motor(load_preset("one_sided", "0.170", track=track), drive_voltage=150.0),
                                      Drive.symmetric(150.0, 31.2e3))
    ratio = op.rotor_amplitude / op.stator_amplitude
    return bool(0.3 <= ratio <= 0.7), f"rotor/stator amplitude = {ratio:.2f}"


CHECKS = {
    "contact sticks at no load and slips near stall": check_stick_slip,
    "two-sided stall torque about twice the one-sided": check_two_sided_torque,
    "rotor vibrates at about half the stator amplitude": check_rotor_amplitude,
}


# ------------------------------------------------------------------------------------------------------
# losses (Figure 5.13)

LOSS_NAMES = ("dielectric", "stator", "rotor", "polymer_normal", "polymer_shear", "friction")


def loss_curve(track="calibrated", damping="measured"):
    """The Figure 5.13 case's curve (ideal wave) on a track and with a stator damping."""
    name, rotor, volt, freq = FIGURE_5_13
    motor = build_motor(load_preset(name, rotor, track=track), drive_voltage=volt, damping=damping)
    return motor, curves.speed_torque_curves(motor, Drive.symmetric(volt, freq))[0]


def loss_shares(curve):
    """At no load, peak efficiency and the stall end: each loss as a share of P_in and of all losses, the vibration
    share (stator + rotor) of all losses, the coupling term and the six-way closure error."""
    stable = [op for op, ok in zip(curve.points, curve.stable, strict=True) if ok]
    picks = {"no load": stable[0], "peak efficiency": max(stable, key=lambda op: op.efficiency), "stall": stable[-1]}
    out = {}
    for label, op in picks.items():
        six = {n: getattr(op.losses, n) for n in LOSS_NAMES}
        total = sum(six.values())
        out[label] = {
            "load_ncm": op.load_torque * NCM, "input_power": op.input_power, "output_power": op.output_power,
            "share_of_input": {n: v / op.input_power for n, v in six.items()},
            "share_of_losses": {n: v / total for n, v in six.items()},
            "vibration_share": (six["stator"] + six["rotor"]) / total,
            "piezoelectric": op.losses.piezoelectric, "numerical": op.losses.numerical,
            "closure": (op.input_power - op.output_power - total) / op.input_power,
        }
    return out


def stator_split(motor, stator_loss):
    """The stator loss split by the material loss factors (StatorModel.material_loss) and the rest [W]."""
    s = motor.stator
    eta = float(np.mean(s.loss_factor))
    parts = {m: stator_loss * v / eta for m, v in s.material_loss.items()}
    parts["unattributed (bonds, clamp, electrodes)"] = stator_loss - sum(parts.values())
    return parts


def plot_losses(curve, out_path, title):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    pts = [op for op, ok in zip(curve.points, curve.stable, strict=True) if ok]
    torque = np.array([op.load_torque for op in pts]) * NCM
    data = {n: np.array([getattr(op.losses, n) for op in pts]) for n in LOSS_NAMES}
    data["output"] = np.array([op.output_power for op in pts])
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(12, 4.5))
    bottom = np.zeros_like(torque)
    for n, v in data.items():
        ax1.plot(torque, v, label=n.replace("_", " "))
        ax2.fill_between(torque, bottom, bottom + v, label=n.replace("_", " "), alpha=0.8)
        bottom = bottom + v
    ax2.plot(torque, [op.input_power for op in pts], "k--", label="input power")
    ax1.set(xlabel="torque (N cm)", ylabel="power (W)", title="(a) absolute")
    ax2.set(xlabel="torque (N cm)", ylabel="power (W)", title="(b) stacked")
    ax1.legend(fontsize=8)
    ax2.legend(fontsize=8)
    fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(out_path, dpi=110)
    plt.close(fig)


# ------------------------------------------------------------------------------------------------------
# reports


def _cell(value, measured, kind, ok, lo, hi):
    digits = 1 if kind == "max_power" else 0
    if value is None:
        return "– / " + f"{measured:.{digits}f}"
    err = f"{100 * (value / measured - 1):+.0f}%" if kind != "peak_efficiency" else f"{value - measured:+.0f} pt"
    band = "" if lo is None else f" [{lo:.{digits}f}–{hi:.{digits}f}]"
    return f"{value:.{digits}f} / {measured:.{digits}f} ({err}){'' if ok else ' ✗'}{band}"


SCALE = {"no_load_speed": RPM, "stall_torque": NCM, "max_power": 1.0, "peak_efficiency": 100.0}


def _row_line(p):
    row, errs = p.row, errors(p.row, p.curve)
    ok = within_targets(errs)
    cells = []
    for k in METRICS:
        lo, hi = p.band_range(k)
        s = SCALE[k]
        cells.append(_cell(None if p.curve is None else p.metric(k) * s, row[k] * s, k, ok[k],
                           None if lo is None else lo * s, None if hi is None else hi * s))
    mark = " †" if is_calibration_row(row) else ""
    end = p.curve.end if p.curve else "no steady state"
    others = ", ".join(f"{c.no_load_speed * RPM:.0f}" for c in p.branches[1:])
    return (f"| {row['motor']}{mark} | {row['rotor']} | {row['voltage']:.0f} | {row['frequency'] / 1e3:.1f} | "
            f"{p.model.replace('nonideal', 'non-ideal')} | " + " | ".join(cells)
            + f" | {end} | {others or '–'} |")


HEADER = ["| motor | rotor (in) | V_p | f (kHz) | model | no-load speed (rpm) | stall torque (N cm) | max power (W) | "
          "peak efficiency (%) | stall is | other branches: no-load rpm |",
          "|---|---|---|---|---|---|---|---|---|---|---|"]


def hit_counts(predictions, track):
    """Within-target counts of the primary model's held-out rows of a track: {metric: (hits, rows)}."""
    held = [p for p in predictions if p.track == track and p.model == primary_model(p.row["motor"])
            and role(p.row, track) == "held_out"]
    return {k: (sum(within_targets(errors(p.row, p.curve))[k] for p in held), len(held)) for k in METRICS}


CSV_HEADER = ["motor", "rotor", "voltage_vp", "frequency_khz", "model", "no_load_speed_rpm",
              "measured_no_load_speed_rpm", "stall_torque_ncm", "measured_stall_torque_ncm", "max_power_w",
              "measured_max_power_w", "peak_efficiency_pct", "measured_peak_efficiency_pct", "curve_end", "track",
              "role", "primary", "branches", "no_load_speed_rpm_band", "stall_torque_ncm_band", "max_power_w_band",
              "peak_efficiency_pct_band"]


def _csv_row(p):
    row, c = p.row, p.curve

    def v(name, digits):
        return "" if c is None else round(p.metric(name) * SCALE[name], digits)

    def band(name, digits):
        lo, hi = p.band_range(name)
        return "" if lo is None else f"{lo * SCALE[name]:.{digits}f}..{hi * SCALE[name]:.{digits}f}"

    return [row["motor"], row["rotor"], row["voltage"], row["frequency"] / 1e3, p.model, v("no_load_speed", 2),
            round(row["no_load_speed"] * RPM, 2), v("stall_torque", 2), round(row["stall_torque"] * NCM, 2),
            v("max_power", 3), row["max_power"], v("peak_efficiency", 2), round(100 * row["peak_efficiency"], 2),
            c.end if c else "no steady state", p.track, role(row, p.track),
            int(p.model == primary_model(row["motor"])), len(p.branches), band("no_load_speed", 1),
            band("stall_torque", 1), band("max_power", 2), band("peak_efficiency", 1)]


def write_reports(predictions, extras, out_dir):
    """Markdown, CSV and PNGs of a validation run into ``out_dir``."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    lines = ["# Validation against Table 4.1 (predicted / measured)", "",
             "Generated by `twm validate` (reports/validation.py). Each cell is predicted / measured (error) "
             "[lowest–highest prediction over f − 1 %, f, f + 1 %: the calibrated track]; ✗ marks a miss of the "
             "target (held-out rows of "
             "the calibrated track: no-load speed ±15 %, stall torque ±20 %, max power ±25 %, peak efficiency "
             "±5 points; the a-priori track is marked against the same, reported not targeted). † marks a "
             "family's calibration row. Stall torque is the largest load on the branch a driver reaches "
             "(steady_state.curves), and the column after the four says why it is there. The primary model is "
             "the non-ideal one for the in-house stators (they split their modes), the ideal one for the USR60. "
             "The authentic USR60 uses NEPEC N-61 constants (Table 3.6 supplier ratios, lower confidence) and is "
             "not among the thesis's own simulations.", ""]
    lines += extras.get("summary", [])
    for track in TRACKS:
        title = {"calibrated": "Calibrated track (the default for emulation)",
                 "a_priori": "A-priori track (no performance data used)"}[track]
        lines += ["", f"## {title}", ""] + HEADER
        lines += [_row_line(p) for p in predictions if p.track == track]
        counts = hit_counts(predictions, track)
        rows = counts["no_load_speed"][1]
        lines += ["", f"Held-out rows within target (primary model, {rows} rows): "
                  + ", ".join(f"{k.replace('_', ' ')} {h}/{n}" for k, (h, n) in counts.items()) + "."]
        lines += ["", "Rotor-thickness trends (primary model, consecutive rotors; sign agreement):", "",
                  "| motor | rotors (in) | quantity | measured change | predicted change | sign right |",
                  "|---|---|---|---|---|---|"]
        for motor, a, b, metric, measured, predicted, ok in trends(predictions, track):
            s = SCALE[metric]
            lines.append(f"| {motor} | {a} → {b} | {metric.replace('_', ' ')} | {measured * s:+.0f} | "
                         f"{predicted * s:+.0f} | {'yes' if ok else 'no'} |")
    lines += extras.get("sections", [])
    (out_dir / "validation.md").write_text("\n".join(lines) + "\n")
    with open(out_dir / "validation.csv", "w", newline="") as fh:
        writer = csv.writer(fh)
        writer.writerow(CSV_HEADER)
        writer.writerows(_csv_row(p) for p in predictions)
    _plot_motors(predictions, out_dir)


def _plot_motors(predictions, out_dir):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    for track in TRACKS:
        for motor in dict.fromkeys(p.row["motor"] for p in predictions):
            preds = [p for p in predictions if p.track == track and p.row["motor"] == motor]
            if not preds:
                continue
            fig, axes = plt.subplots(1, 3, figsize=(15, 4.5))
            rows = list(dict.fromkeys((p.row["rotor"], p.row["voltage"], p.row["frequency"]) for p in preds))
            for k, key in enumerate(rows):
                colour = f"C{k}"
                for p in preds:
                    if (p.row["rotor"], p.row["voltage"], p.row["frequency"]) != key or p.curve is None:
                        continue
                    style = "-" if p.model == primary_model(motor) else ":"
                    c = p.curve
                    label = f"{key[0]}\" {key[1]:.0f} V {key[2] / 1e3:.1f} kHz" if style == "-" else None
                    axes[0].plot(c.torque * NCM, c.speed * RPM, style, color=colour, label=label)
                    axes[1].plot(c.torque * NCM, c.input_power, style, color=colour)
                    axes[2].plot(c.torque * NCM, 100 * c.efficiency, style, color=colour)
                row = next(p.row for p in preds if (p.row["rotor"], p.row["voltage"], p.row["frequency"]) == key)
                axes[0].plot([0], [row["no_load_speed"] * RPM], "o", color=colour)
                axes[0].plot([row["stall_torque"] * NCM], [0], "x", color=colour, ms=9)
                axes[2].plot([row["stall_torque"] * NCM * 0.66], [100 * row["peak_efficiency"]], "*", color=colour,
                             ms=10)
            axes[0].set(xlabel="torque (N cm)", ylabel="speed (rpm)", title=f"{motor} ({track}): speed")
            axes[1].set(xlabel="torque (N cm)", ylabel="input power (W)", title="input power")
            axes[2].set(xlabel="torque (N cm)", ylabel="efficiency (%)", title="efficiency")
            axes[0].legend(fontsize=7, title="solid: primary model, dotted: the other; o/x/*: measured",
                           title_fontsize=7)
            for ax in axes:
                ax.grid(alpha=0.3)
            fig.tight_layout()
            fig.savefig(out_dir / f"{motor}_{track}.png", dpi=110)
            plt.close(fig)


def _admittance_section(out_dir):
    lines = ["", "## Stator admittance against Table 3.4 (requirement: within the measurement spread)", "",
             "Model arrays read as the thesis read its traces (20 °C, low field, measured split and rotation, "
             "measured damping; reports/table_3_4.py gives the spread of each quantity). k_eff is held to its "
             "tooth-stiffness-corrected target (the rigid teeth read it low by an estimated b, "
             "reports/fit_geometry.py); the raw error against the table is given too. Plots: "
             "`admittance_<stator>.png`.", "",
             "| stator | track | array | quantity | Table 3.4 | target | model | error | raw error | spread | within |",
             "|---|---|---|---|---|---|---|---|---|---|---|"]
    unit = {"f_r": (1e-3, "kHz", 3), "capacitance": (1e9, "nF", 2), "q_m": (1.0, "", 0), "k_eff": (100.0, "%", 2)}
    for name in ("usr60", "mock_shinsei", "one_sided", "two_sided"):
        for track in TRACKS:
            for c in table_3_4.compare(load_preset(name, track=track)):
                s, u, d = unit[c.quantity]
                note = "" if c.expected else " (N-61, lower confidence)"
                lines.append(f"| {name} | {track} | {c.array} | {c.quantity} | {c.measured * s:.{d}f} {u} | "
                             f"{c.target * s:.{d}f} | {c.model * s:.{d}f} | {100 * c.error:+.2f} % | "
                             f"{100 * c.raw_error:+.2f} % | ±{100 * c.spread:.2f} % | "
                             f"{'yes' if c.ok else 'no'}{note} |")
        table_3_4.plot(name, Path(out_dir) / f"admittance_{name}.png")
    return lines


def _loss_section(out_dir):
    lines = ["", "## Loss contributions at the Figure 5.13 case (one-sided, 0.170 in, 150 V_p, 31.6 kHz, ideal "
             "wave)", ""]
    for track, damping in (("calibrated", "measured"), ("a_priori", "measured"), ("a_priori", "material")):
        motor, curve = loss_curve(track, damping)
        shares = loss_shares(curve)
        plot_losses(curve, Path(out_dir) / f"loss_breakdown_{track}_{damping}.png",
                    f"Contributions to the input power: one-sided 0.170\", 31.6 kHz, 150 V_p, ideal wave "
                    f"({track}, {damping} damping; Figure 5.13)")
        lines += [f"### {track} track, {damping} stator damping", "",
                  "| point | load (N cm) | P_in (W) | P_out (W) | " + " | ".join(n.replace("_", " ") for n in LOSS_NAMES)
                  + " | (stator + rotor) / losses | coupling term (W) | closure |",
                  "|---|---|---|---|" + "---|" * len(LOSS_NAMES) + "---|---|---|"]
        for label, s in shares.items():
            lines.append(f"| {label} | {s['load_ncm']:.0f} | {s['input_power']:.2f} | {s['output_power']:.2f} | "
                         + " | ".join(f"{100 * s['share_of_input'][n]:.0f} %" for n in LOSS_NAMES)
                         + f" | {100 * s['vibration_share']:.0f} % | {s['piezoelectric']:+.3f} | "
                         f"{100 * s['closure']:+.2f} % |")
        peak = max((op for op, ok in zip(curve.points, curve.stable, strict=True) if ok), key=lambda op: op.efficiency)
        split = stator_split(motor, peak.losses.stator)
        lines += ["", "Stator loss at peak efficiency split by the material loss factors: "
                  + ", ".join(f"{k} {v:.2f} W" for k, v in split.items()) + ".", ""]
    return lines


def run(out_dir, tracks=TRACKS, motors=None, band=True, with_sensitivity=True, progress=True):
    """Run the whole validation and write its reports; returns the predictions."""
    from tqdm import tqdm

    Path(out_dir).mkdir(parents=True, exist_ok=True)
    rows = [r for r in table_4_1() if motors is None or r["motor"] in motors]
    jobs = [(r, t, m) for t in tracks for r in rows for m in (("ideal", "nonideal") if r["motor"] in IN_HOUSE
                                                              else ("ideal",))]
    predictions = []
    bar = tqdm(jobs, desc="validate", unit="curve", disable=not progress)
    for row, track, model in bar:
        bar.set_postfix_str(f"{track} {row['motor']} {row['rotor']} {row['voltage']:.0f} V {model}")
        predictions.append(predict(row, track, model, band and track == "calibrated"))
    bar.close()
    extras = {"summary": _summary(predictions), "sections": []}
    extras["sections"] += _two_sided_section(predictions)
    extras["sections"] += ["", "## Qualitative findings of the thesis (calibrated track)", "",
                           "| finding | holds | model |", "|---|---|---|"]
    extras["sections"] += [f"| {name} | {'yes' if ok else 'no'} | {detail} |"
                           for name, (ok, detail) in ((n, f()) for n, f in CHECKS.items())]
    extras["sections"] += _admittance_section(out_dir)
    extras["sections"] += _loss_section(out_dir)
    if with_sensitivity:
        extras["sections"] += ["", "## Sensitivity to the dimensions the thesis does not give", "",
                               sensitivity.__doc__.split("\n\n")[1].replace("\n", " "), ""]
        extras["sections"] += sensitivity.markdown(sensitivity.table())
    write_reports(predictions, extras, out_dir)
    return predictions


def _summary(predictions):
    lines = ["## Summary", ""]
    for family in FAMILIES:
        preset = load_preset(family.members[0])
        cal = preset.raw["calibration"]
        lines.append(f"* Calibration, {family.name} family ({', '.join(family.members)}): {cal['dimension']} = "
                     f"{1e3 * cal['value_m']:.3f} mm (a priori "
                     f"{1e3 * _a_priori_value(family):.3f} mm), from {cal['row']}; re-fitted "
                     + ", ".join(f"{k} {1e3 * v:.3f} mm" for k, v in cal["refit"].items()) + ".")
    for track in TRACKS:
        counts = hit_counts(predictions, track)
        lines.append(f"* {track}: held-out rows within target: "
                     + ", ".join(f"{k.replace('_', ' ')} {h}/{n}" for k, (h, n) in counts.items()) + ".")
    rated = next((p for p in predictions if p.track == "calibrated" and p.row["motor"] == "usr60"
                  and p.row["rotor"] == "nom"), None)
    if rated is not None:
        ok = within_targets(errors(rated.row, rated.curve))
        lines.append("* USR60 at its rated drive (nominal rotor, 150 V_p, 40.6 kHz, the motor of `make demo`), "
                     "calibrated: " + ", ".join(f"{k.replace('_', ' ')} {'within' if v else 'outside'}"
                                                for k, v in ok.items()) + ".")
    return lines


def _a_priori_value(family):
    from ..physics.structure.dimensions import dimension
    from ..physics.structure.presets import preset_mapping

    data = preset_mapping(load_preset(family.members[0]))
    return dimension(data, family.scalar).get(data)


def _two_sided_section(predictions):
    """5.5.4: measured two-sided torque and power saturate below the model; what the model predicts there."""
    lines = ["", "## Two-sided motor: torque and power (5.5.4)", "",
             "The thesis found the measured two-sided speed-torque curves agree with the simulation below about "
             "120 N cm, where the measured speed drops prematurely (\"the cause of the premature torque barrier is "
             "not presently understood\"), so the measured stall torque and power saturate below the model; it "
             "expects the motor's potential at about twice the one-sided stall torque and output power (260 N cm "
             "and 15 W from its 32.4 kHz simulation at 175 V_p). Model (calibrated, primary) against measured and "
             "against twice the one-sided 0.170 in row at 175 V_p:", "",
             "| rotors (in) | stall torque: model / measured (N cm) | max power: model / measured (W) | stall is |",
             "|---|---|---|---|"]
    one = next((p for p in predictions if p.track == "calibrated" and p.row["motor"] == "one_sided"
                and p.row["rotor"] == "0.170" and p.row["voltage"] == 175.0 and p.model == "nonideal"), None)
    for p in predictions:
        if p.track == "calibrated" and p.row["motor"] == "two_sided" and p.model == "nonideal" and p.curve:
            lines.append(f"| {p.row['rotor']} | {p.curve.stall_torque * NCM:.0f} / {p.row['stall_torque'] * NCM:.0f} "
                         f"| {p.curve.max_power:.1f} / {p.row['max_power']:.1f} | {p.curve.end} |")
    if one is not None and one.curve is not None:
        lines += ["", f"Twice the one-sided 0.170 in prediction at 175 V_p: {2 * one.curve.stall_torque * NCM:.0f} N cm "
                  f"and {2 * one.curve.max_power:.1f} W (measured one-sided: {one.row['stall_torque'] * NCM:.0f} N cm, "
                  f"{one.row['max_power']:.1f} W)."]
    return lines


def add_arguments(parser):
    """Arguments of ``twm validate``."""
    parser.add_argument("--out", default="docs/validation", help="output directory (default: docs/validation)")
    parser.add_argument("--track", action="append", choices=TRACKS, help="only these tracks (repeatable)")
    parser.add_argument("--motor", action="append", choices=["usr60", *IN_HOUSE],
                        help="only these motors (repeatable)")
    parser.add_argument("--no-band", action="store_true", help="skip the f ± 1 %% predictions (calibrated track)")
    parser.add_argument("--no-sensitivity", action="store_true", help="skip the sensitivity table")


def run_from_args(args):
    """Run ``twm validate`` with parsed arguments; returns the exit status."""
    run(args.out, tracks=tuple(args.track or TRACKS), motors=args.motor, band=not args.no_band,
        with_sensitivity=not args.no_sensitivity)
    print(f"wrote {args.out}/validation.md, validation.csv, <motor>_<track>.png, admittance_<stator>.png, "
          "loss_breakdown_*.png")
    return 0


def main(argv=None):
    """``python -m twm_model.reports.validation``: same as ``twm validate``."""
    parser = argparse.ArgumentParser(prog="twm validate", description=__doc__.splitlines()[0])
    add_arguments(parser)
    return run_from_args(parser.parse_args(argv))


if __name__ == "__main__":
    sys.exit(main())

