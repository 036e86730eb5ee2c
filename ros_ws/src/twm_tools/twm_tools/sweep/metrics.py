"""What a sweep measures in each run, computed in memory from the engine's ticks (no bag is read back).

The speed response is measured in a window [t0, t1] of scenario time (the sweep file's ``metrics.window``;
default the whole run), on the motor's true shaft speed y(t) (``MotorState.speed``, signed) and the
commanded speed r(t) (the DriverCommand: ``direction * speed_setpoint``, 0 while not enabled):

* y0 = y(t0); the final value yf = the mean of y over the last ``steady`` seconds of the window;
* ``speed_error_rad_s`` = (yf - r(t1)) in the commanded direction: negative when slower than commanded;
* ``settling_time_s``: from t0 until y enters the band yf ± ``band`` |yf - y0| for good (0 when it never
  leaves it; NaN when it is outside the band at t1, not settled, or yf = y0);
* ``overshoot_pct``: the largest excursion of y beyond yf in the direction of the change yf - y0, in % of
  |yf - y0| (0 when y never passes yf; NaN when not settled, as yf is then no final value, or yf = y0).

The rest covers the whole run: peak and final stator and rotor temperatures, the electrical energy into
the motor and the mechanical energy out (trapezoidal integrals of ``input_power`` and ``output_power``), the
faults the driver raised (``DriverStatus.active_faults``) and the time it spent in each state. Every column,
with its unit, is in :data:`COLUMNS`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from twm_driver_emu.driver import STATE_NAMES

KELVIN = 273.15

#: Result columns of a run: name -> (kind: "float", "int" or "str"; what it is, with its unit).
COLUMNS = {
    "setpoint_rad_s": ("float", "commanded speed r(t1), signed [rad/s]"),
    "final_speed_rad_s": ("float", "final value yf: mean shaft speed over the window's steady part [rad/s]"),
    "speed_error_rad_s": ("float", "yf - r(t1) in the commanded direction [rad/s]"),
    "settling_time_s": ("float", "time from t0 to entering yf +- band |yf - y0| for good [s]"),
    "overshoot_pct": ("float", "largest excursion beyond yf in the direction of the change, % of |yf - y0|"),
    "stator_temp_peak_c": ("float", "highest stator temperature [degC]"),
    "stator_temp_final_c": ("float", "stator temperature at the end [degC]"),
    "rotor_temp_peak_c": ("float", "highest rotor temperature [degC]"),
    "rotor_temp_final_c": ("float", "rotor temperature at the end [degC]"),
    "energy_in_j": ("float", "electrical energy into the motor terminals [J]"),
    "energy_out_j": ("float", "mechanical energy out of the shaft [J]"),
    "faults": ("str", "faults the driver raised, ';'-separated, in order of first appearance"),
    "fault_count": ("int", "times a fault became active [-]"),
    **{f"time_{name}_s": ("float", f"time the driver spent in state {name} [s]") for name in STATE_NAMES.values()},
}


@dataclass(frozen=True)
class Settings:
    """How the speed response is measured (module docstring).

    Parameters
    ----------
    window : (float, float) or None
        [t0, t1] of scenario time [s]; None: the whole run.
    band : float
        Half-width of the settling band, as a fraction of the speed change |yf - y0| [-].
    steady : float
        Length of the window's end over which the final value is averaged [s].
    """

    window: tuple | None = None
    band: float = 0.02
    steady: float = 1.0


class Collector:
    """An :class:`~twm_tools.engine.Engine` observer: keeps what the metrics need from every tick.

    Parameters
    ----------
    settings : Settings
        With the window resolved (not None).
    """

    def __init__(self, settings: Settings):
        self.settings = settings
        self.t, self.speed, self.setpoint = [], [], []
        self.power_in, self.power_out, self.stator, self.rotor = [], [], [], []
        self.states = []
        self.command = 0.0
        self.state = ""
        self.active = set()
        self.raised = {}  # fault name -> times it became active (insertion order: first appearance)

    def __call__(self, tick):
        s = tick.snapshot
        for topic, fields in tick.messages:
            if topic == "/twm/driver_command":
                self.command = fields["direction"] * fields["speed_setpoint"] if fields["enable"] else 0.0
            elif topic == "/twm/driver_status":
                self.state = fields["state_name"]
                active = set(fields["active_faults"])
                for name in fields["active_faults"]:
                    if name not in self.active:
                        self.raised[name] = self.raised.get(name, 0) + 1
                self.active = active
        self.t.append(tick.t)
        self.speed.append(s.speed)
        self.setpoint.append(self.command)
        self.power_in.append(s.input_power)
        self.power_out.append(s.output_power)
        self.stator.append(s.stator_temperature)
        self.rotor.append(s.rotor_temperature)
        self.states.append(self.state)

    def metrics(self) -> dict:
        """The run's values of :data:`COLUMNS`."""
        t, y = np.asarray(self.t), np.asarray(self.speed)
        stator, rotor = np.asarray(self.stator) - KELVIN, np.asarray(self.rotor) - KELVIN
        out = step_response(t, y, np.asarray(self.setpoint), self.settings)
        out.update(
            stator_temp_peak_c=float(stator.max()), stator_temp_final_c=float(stator[-1]),
            rotor_temp_peak_c=float(rotor.max()), rotor_temp_final_c=float(rotor[-1]),
            energy_in_j=float(np.trapezoid(self.power_in, t)), energy_out_j=float(np.trapezoid(self.power_out, t)),
            faults=";".join(self.raised), fault_count=sum(self.raised.values()),
        )
        held = dict.fromkeys(STATE_NAMES.values(), 0.0)
        for state, dt in zip(self.states, np.diff(t), strict=False):  # each state holds until the next tick
            held[state] += float(dt)
        out.update({f"time_{name}_s": value for name, value in held.items()})
        return out


def step_response(t, y, r, settings: Settings) -> dict:
    """Speed-response metrics of samples ``y`` [rad/s] at times ``t`` [s] with commanded speed ``r`` [rad/s]
    in ``settings.window`` (module docstring): setpoint, final value, speed error, overshoot, settling time."""
    t0, t1 = settings.window
    inside = (t >= t0 - 1e-9) & (t <= t1 + 1e-9)
    tw, yw = t[inside], y[inside]
    yf = float(yw[tw >= t1 - settings.steady - 1e-9].mean())
    setpoint = float(r[inside][-1])
    direction = -1.0 if setpoint < 0.0 else 1.0
    out = {"setpoint_rad_s": setpoint, "final_speed_rad_s": yf, "speed_error_rad_s": direction * (yf - setpoint)}
    change = yf - float(yw[0])
    outside = np.flatnonzero(np.abs(yw - yf) > settings.band * abs(change))
    if change == 0.0 or (outside.size and outside[-1] == yw.size - 1):
        return out | {"overshoot_pct": math.nan, "settling_time_s": math.nan}
    excursion = float(np.max((1.0 if change > 0.0 else -1.0) * (yw - yf)))
    out["overshoot_pct"] = 100.0 * max(0.0, excursion) / abs(change)
    out["settling_time_s"] = float(tw[outside[-1] + 1] - t0) if outside.size else 0.0
    return out
