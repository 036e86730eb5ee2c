"""The emulated output stage: DC supply with sag, boost amplifier with saturation, slew and current limits.

Supply. The DC source (``supply.voltage_v``, reduced by an injected sag) feeds the amplifier through
``supply.internal_resistance_ohm``. The stage draws the motor's real input power (measured:
``ElectricalFeedback.input_power``), the copper loss of the phase currents in ``output.output_resistance_ohm``,
divided by ``supply.efficiency``, plus ``supply.quiescent_power_w``. The bus voltage solves
V_bus = V_src - R I, I = P / V_bus; a demand beyond the source's current limit pulls the bus down in
proportion to the overload (constant-current mode).

Amplifier. The peak output is at most ``boost_gain`` x V_bus (full modulation) and never above
``output.voltage_limit_peak``: a command above that saturates (clipped, flagged). A phase current above
``output.current_limit_a`` folds the output back; above ``output.current_trip_a`` the amplifier trips.
Amplitude, frequency and phase are slew-limited; the frequency may jump (pull-out recovery) and the phase
flips sign only at zero amplitude.
"""

import math
from dataclasses import dataclass

from .signals import clamp, rate_limit


@dataclass(slots=True)
class Applied:
    """The output of one control step (what the DriveCommand carries)."""

    enable: bool
    amplitude_a: float
    amplitude_b: float
    frequency: float
    phase_b: float


def bus_voltage(cfg, sag, input_power, current_a, current_b):
    """(bus voltage [V], supply current [A]) of the supply under the stage's present demand."""
    s, o = cfg.supply, cfg.output
    v_src = s.voltage_v * (1.0 - clamp(sag, 0.0, 1.0))
    p_in = max(input_power, 0.0) if math.isfinite(input_power) else 0.0
    ia = current_a if math.isfinite(current_a) else 0.0
    ib = current_b if math.isfinite(current_b) else 0.0
    p = (p_in + 0.5 * o.output_resistance_ohm * (ia * ia + ib * ib)) / s.efficiency + s.quiescent_power_w
    if v_src <= 0.0:
        return 0.0, 0.0
    disc = v_src * v_src - 4.0 * s.internal_resistance_ohm * p
    v_bus = 0.5 * (v_src + math.sqrt(disc)) if disc >= 0.0 else 0.5 * v_src
    current = p / v_bus if v_bus > 0.0 else 0.0
    if current > s.current_limit_a or disc < 0.0:
        # constant-current limit: the source delivers at most p_cc; the stage's constant-power demand pulls the
        # bus down in proportion (the output limit follows the bus, the demand falls, the loop settles there)
        v_cc = max(v_src - s.internal_resistance_ohm * s.current_limit_a, 0.0)
        p_cc = v_cc * s.current_limit_a
        v_bus = min(v_bus, v_cc * min(1.0, p_cc / p))
        current = min(current, s.current_limit_a)
    return v_bus, current


class OutputStage:
    def __init__(self, cfg):
        self.cfg = cfg
        self.amplitude = 0.0  # common amplitude of both phases before a lost phase is zeroed [V peak]
        self.frequency = cfg.frequency.start_hz
        self.phase = math.pi / 2
        self.foldback = 1.0
        self.saturated = False
        self.current_limited = False
        self.v_max = cfg.output.voltage_limit_peak

    def off(self):
        self.amplitude = 0.0
        self.foldback = 1.0
        self.saturated = False

    def step(self, dt, v_target, f_target, phase_target, v_bus, i_max, f_lo, f_hi, jump=False):
        """Advance the stage by ``dt`` toward the targets; returns the new common amplitude.

        ``i_max`` is the largest measured phase current [A] (for the foldback); ``f_lo``/``f_hi`` bound the
        frequency (floor and band); ``jump`` moves the frequency to its target at once.
        """
        cfg = self.cfg
        o, f = cfg.output, cfg.frequency
        i_limit, foldback = o.current_limit_a, self.foldback
        was_off = self.amplitude <= 0.0  # the output this step starts from
        if math.isfinite(i_max) and i_max > i_limit:
            self.foldback = foldback = max(0.1, foldback - 2.0 * dt * (i_max / i_limit - 1.0) - 0.02)
            self.current_limited = True
        else:
            if foldback < 1.0 and (not math.isfinite(i_max) or i_max < 0.95 * i_limit):
                self.foldback = foldback = min(1.0, foldback + 0.5 * dt)
            self.current_limited = foldback < 1.0
        self.v_max = v_max = min(o.voltage_limit_peak, cfg.supply.boost_gain * v_bus) * foldback
        # the sign of the phase flips only at zero output: from zero it takes the new sign at once, while
        # running the output ramps down to zero first
        flip = not was_off and math.copysign(1.0, phase_target) != math.copysign(1.0, self.phase)
        wanted = 0.0 if flip else max(0.0, v_target)
        self.saturated = wanted > v_max + 1e-9
        self.amplitude = amplitude = min(rate_limit(self.amplitude, min(wanted, v_max), o.amplitude_slew_v_per_s, dt),
                                         v_max)
        f_target = clamp(f_target, f_lo, f_hi)
        if jump:
            self.frequency = f_target
        else:
            lo, hi = f.band_hz
            self.frequency = clamp(rate_limit(self.frequency, f_target, f.slew_hz_per_s, dt), lo, hi)
        phase = self.phase
        if was_off or amplitude <= 0.0:
            self.phase = phase_target  # the sign flips only at zero output: the step starts or ends there
        elif math.copysign(1.0, phase_target) != math.copysign(1.0, phase):
            self.phase = math.copysign(max(abs(rate_limit(abs(phase), 0.0, o.phase_slew_rad_per_s, dt)), 1e-6), phase)
        else:
            self.phase = rate_limit(phase, phase_target, o.phase_slew_rad_per_s, dt)
        return amplitude
