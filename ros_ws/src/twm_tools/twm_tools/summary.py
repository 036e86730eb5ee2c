"""A summary figure of a run (PNG): the time histories that matter for the motor, from its bag."""

from __future__ import annotations

import math

import numpy as np

from twm_tools.bag_reader import Bag

FIELDS = {
    "twm_msgs/msg/MotorState": (
        "speed", "load_torque", "interface_torque", "input_power", "output_power", "efficiency", "stator_temperature",
        "rotor_temperature", "housing_temperature", "ambient_temperature", "drive_frequency", "stator_resonance",
    ),
    "twm_msgs/msg/DriverStatus": (
        "speed_setpoint", "resonance_estimate", "frequency", "sensor_amplitude", "sensor_amplitude_target", "state",
    ),
    "twm_msgs/msg/ElectricalFeedback": ("sensor_amplitude",),
}


def series(bag_path) -> dict:
    """{type: {field: (t [s since the first stamp], values)}} for the fields plotted, plus driver state names."""
    out: dict = {t: {f: ([], []) for f in fields} for t, fields in FIELDS.items()}
    states = []  # (t, name)
    t0 = None
    with Bag(bag_path) as bag:
        topics = [t.name for t in bag.topics.values() if t.type in FIELDS]
        for raw, msg in bag.decoded(topics):
            ns = msg.header.stamp.sec * 1_000_000_000 + msg.header.stamp.nanosec
            t0 = ns if t0 is None else t0
            t = (ns - t0) / 1e9
            for field in FIELDS[raw.type]:
                ts, vs = out[raw.type][field]
                ts.append(t)
                vs.append(float(getattr(msg, field)))
            if raw.type == "twm_msgs/msg/DriverStatus" and (not states or states[-1][1] != msg.state_name):
                states.append((t, msg.state_name))
    arrays = {ty: {f: (np.asarray(ts), np.asarray(vs)) for f, (ts, vs) in fs.items()} for ty, fs in out.items()}
    arrays["states"] = states
    return arrays


def plot(bag_path, png_path, title: str | None = None) -> str:
    """Write the summary figure of the run in ``bag_path`` to ``png_path``; returns the path."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    s = series(bag_path)
    ms, ds, ef = s["twm_msgs/msg/MotorState"], s["twm_msgs/msg/DriverStatus"], s["twm_msgs/msg/ElectricalFeedback"]
    fig, axes = plt.subplots(3, 2, figsize=(13, 10), sharex=True, constrained_layout=True)
    fig.suptitle(title or f"twm run {bag_path}")

    def line(ax, data, field, label, **kw):
        t, v = data[field]
        if len(t):
            ax.plot(t, v, label=label, **kw)

    ax = axes[0, 0]
    line(ax, ms, "speed", "motor speed (model)")
    line(ax, ds, "speed_setpoint", "setpoint (driver)", ls="--")
    ax.set_ylabel("speed [rad/s]")
    ax = axes[0, 1]
    line(ax, ms, "load_torque", "load torque")
    line(ax, ms, "interface_torque", "interface torque")
    ax.set_ylabel("torque [N m]")
    ax = axes[1, 0]
    line(ax, ms, "input_power", "input power")
    line(ax, ms, "output_power", "output power")
    ax.set_ylabel("power [W]")
    twin = ax.twinx()
    t, eff = ms["efficiency"]
    if len(t):
        twin.plot(t, 100 * eff, color="tab:green", alpha=0.6, label="efficiency")
    twin.set_ylabel("efficiency [%]")
    ax = axes[1, 1]
    for field, label in (("stator_temperature", "stator"), ("rotor_temperature", "rotor"),
                         ("housing_temperature", "housing"), ("ambient_temperature", "ambient")):
        line(ax, ms, field, label)
    ax.set_ylabel("temperature [degC]")
    ax = axes[2, 0]
    line(ax, ms, "drive_frequency", "drive frequency")
    t, res = ds["resonance_estimate"]
    if len(t) and np.any(np.isfinite(res)):
        ax.plot(t, res, ls="--", label="resonance estimate (driver)")
    line(ax, ms, "stator_resonance", "stator resonance (model)", ls=":")
    ax.set_ylabel("frequency [Hz]")
    ax.set_xlabel("time [s]")
    ax = axes[2, 1]
    line(ax, ef, "sensor_amplitude", "sensor amplitude (terminals)")
    t, target = ds["sensor_amplitude_target"]
    if len(t) and np.any(np.isfinite(target)):
        ax.plot(t, target, ls="--", label="target (driver)")
    ax.set_ylabel("sensor amplitude [V]")
    ax.set_xlabel("time [s]")
    for t, name in s["states"]:
        ax.axvline(t, color="grey", lw=0.6, alpha=0.5)
        ax.text(t, 1.0, f" {name}", transform=ax.get_xaxis_transform(), rotation=90, va="top", fontsize=7,
                color="grey")
    for a in axes.flat:
        a.grid(alpha=0.3)
        if a.get_legend_handles_labels()[0]:
            a.legend(fontsize=8, loc="best")
    fig.savefig(png_path, dpi=100)
    plt.close(fig)
    return str(png_path)


def numbers(bag_path) -> dict:
    """A few headline numbers of a run (for the demo's printout)."""
    s = series(bag_path)
    ms = s["twm_msgs/msg/MotorState"]

    def last(field):
        v = ms[field][1]
        return float(v[-1]) if len(v) else math.nan

    def peak(field):
        v = ms[field][1]
        return float(np.nanmax(v)) if len(v) else math.nan

    t = ms["speed"][0]
    return {
        "duration_s": float(t[-1]) if len(t) else 0.0,
        "max_speed_rad_s": peak("speed"),
        "max_output_power_w": peak("output_power"),
        "max_efficiency": peak("efficiency"),
        "final_stator_temperature_c": last("stator_temperature"),
        "driver_states": [name for _, name in s["states"]],
    }
