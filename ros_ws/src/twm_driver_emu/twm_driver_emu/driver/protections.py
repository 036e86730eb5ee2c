"""Protections: resonance estimate and frequency floor, pull-out detection, thermal derating, debouncing.

Everything here works on what the driver measures (sensor electrode, phase currents, the motor's
temperature sensor, the optional encoder) and on its own output.
"""

import math

from .signals import DecayingPeak, LowPass


class Debounce:
    """True once ``condition`` has held for ``hold`` seconds, and on at least :data:`MIN_SAMPLES` consecutive
    samples, without interruption (one sample after a gap in the samples is not a lasting condition)."""

    MIN_SAMPLES = 3

    def __init__(self, hold):
        self.hold = hold
        self.elapsed = 0.0
        self.samples = 0

    def reset(self):
        self.elapsed = 0.0
        self.samples = 0

    def update(self, condition, dt):
        if condition:
            self.elapsed += dt
            self.samples += 1
        else:
            self.elapsed, self.samples = 0.0, 0
        return condition and self.elapsed >= self.hold - 1e-12 and self.samples >= self.MIN_SAMPLES


def thermal_scale(cfg, temperature_c):
    """Frequency scale of the motor at ``temperature_c`` relative to the reference temperature (1 if unknown)."""
    f = cfg.frequency
    if not math.isfinite(temperature_c):
        return 1.0
    return 1.0 + f.temp_coeff_per_k * (temperature_c - f.reference_temperature_c)


class ResonanceEstimator:
    """The driver's estimate of where the (loaded, nonlinear) resonance curve jumps down: pull-out.

    * factory: ``frequency.nominal_resonance_hz`` (the pull-out frequency measured at the reference
      temperature, rated voltage, no load), scaled with the motor temperature sensor by
      ``frequency.temp_coeff_per_k``. Without a temperature reading it follows the tracking frequency
      instead: while the loop holds the sensor amplitude (or phase), the operating point keeps (nearly) the
      distance to the resonance it had at the end of the start-up sweep;
    * pull-out: the frequency of the last good sample before a detected pull-out is where the curve jumped
      at that temperature. Learned pull-outs are kept: the estimate never falls below the highest one.

    Estimates are stored at the reference temperature and scaled to the present one. The sweep history also
    gives a fit (below resonance 1/g, g the sensor-to-drive gain, is nearly linear in f far from it; the line
    reaches 0 near the resonance), reported as a diagnostic only: on the twm_model USR60 the curve flattens
    near resonance and the fit lands ~0.8 kHz above the measured pull-out.

    Temperatures are in degC; a method that takes ``scale`` wants ``thermal_scale(cfg, temperature_c)`` of its
    ``temperature_c`` (the driver computes it once per step).
    """

    N_FIT = 40

    def __init__(self, cfg):
        self.cfg = cfg
        self.samples = []  # (f, 1/g) of the present sweep
        self.fit_hz = math.nan  # sweep fit (diagnostic), at the temperature of its sweep
        self.follow_hz = math.nan  # estimate following the tracking frequency (no temperature reading)
        self.offset_hz = math.nan  # tracking frequency minus that estimate, from the end of the sweep
        self.pullout_ref_hz = -math.inf  # highest learned pull-out, at the reference temperature
        self.smooth = LowPass(1.0)

    def start_sweep(self):
        self.samples = []

    def add_sweep_sample(self, f, gain):
        if gain > 0.0 and math.isfinite(gain):
            self.samples.append((f, 1.0 / gain))
            del self.samples[: -self.N_FIT]

    def _base(self, temperature_c, scale):
        if math.isfinite(temperature_c) or not math.isfinite(self.follow_hz):
            return self.cfg.frequency.nominal_resonance_hz * scale
        return self.follow_hz

    def end_sweep(self, f_end, temperature_c):
        """The sweep ended at ``f_end``: remember the distance to the estimate, fit the history."""
        if not math.isfinite(temperature_c):
            self.offset_hz = f_end - self._base(temperature_c, thermal_scale(self.cfg, temperature_c))
            self.follow_hz = f_end - self.offset_hz
            self.smooth.reset(self.follow_hz)
        pts, self.samples = self.samples, []
        if len(pts) < 8:
            return
        n = len(pts)
        mf = sum(p[0] for p in pts) / n
        my = sum(p[1] for p in pts) / n
        sff = sum((p[0] - mf) ** 2 for p in pts)
        slope = sum((p[0] - mf) * (p[1] - my) for p in pts) / sff if sff > 0.0 else 0.0
        if slope > 0.0:
            f_r = mf - my / slope
            if self.cfg.frequency.band_hz[0] - 3000.0 < f_r < min(p[0] for p in pts):
                self.fit_hz = f_r

    def track(self, f, temperature_c, dt):
        """Follow the operating point while a tracking loop holds its target (no temperature reading)."""
        if not math.isfinite(temperature_c) and math.isfinite(self.offset_hz):
            self.follow_hz = self.smooth.update(f - self.offset_hz, dt)

    def pullout(self, f, temperature_c):
        self.pullout_ref_hz = max(self.pullout_ref_hz, f / thermal_scale(self.cfg, temperature_c))
        if not math.isfinite(temperature_c):
            self.follow_hz = max(self.follow_hz, f) if math.isfinite(self.follow_hz) else f
            self.offset_hz = math.nan  # re-learned at the end of the recovery sweep
            self.smooth.reset(self.follow_hz)

    def source(self, temperature_c, scale):
        if self.pullout_ref_hz * scale >= self._base(temperature_c, scale):
            return "pullout"
        if math.isfinite(temperature_c):
            return "factory, temperature-compensated"
        return "factory, following the tracking frequency" if math.isfinite(self.follow_hz) else "factory"

    def estimate(self, temperature_c, scale):
        return max(self._base(temperature_c, scale), self.pullout_ref_hz * scale)

    def floor(self, temperature_c, scale, lowest_stable_hz):
        """Lowest frequency allowed now: band, lowest stable frequency, resonance + margin [Hz]."""
        f = self.cfg.frequency
        floor = max(f.band_hz[0], self.estimate(temperature_c, scale) + f.floor_margin_hz)
        if lowest_stable_hz > 0.0:
            floor = max(floor, lowest_stable_hz * scale)
        return min(floor, f.start_hz)


class PulloutDetector:
    """Sensor-to-drive gain collapsing while the frequency is not higher than at its recent peak."""

    CONFIRM = 2  # consecutive collapsed samples

    def __init__(self, cfg):
        p = cfg.protection
        self.low = 0
        self.fraction = p.pullout_gain_fraction
        self.hysteresis = p.pullout_hysteresis_hz
        self.peak = DecayingPeak(p.pullout_window_s)
        self.last_good_hz = math.nan

    def reset(self):
        self.peak.reset()
        self.low = 0
        self.last_good_hz = math.nan

    def update(self, t, gain, f):
        """Returns the frequency of the last good sample when a pull-out is detected, else None."""
        if not (math.isfinite(gain) and gain > 0.0):
            return None
        self.peak.add(t, gain, f)
        pk = self.peak.peak(t)
        if pk is None:
            return None
        if gain < self.fraction * pk[1] and f <= pk[2] + self.hysteresis:
            self.low += 1
            if self.low >= self.CONFIRM:
                return self.last_good_hz if math.isfinite(self.last_good_hz) else pk[2]
            return None
        self.low = 0
        self.last_good_hz = f
        return None


class ThermalProtection:
    """Derating above the warning temperature, shutdown at the limit, restart below limit - hysteresis."""

    def __init__(self, cfg):
        self.cfg = cfg
        self.shutdown = False

    def update(self, temperature_c):
        """(derate factor 0..1, shutdown)."""
        p = self.cfg.protection
        if not math.isfinite(temperature_c):
            return 1.0, self.shutdown
        if temperature_c >= p.temperature_limit_c:
            self.shutdown = True
        elif self.shutdown and temperature_c < p.temperature_limit_c - p.temperature_hysteresis_k:
            self.shutdown = False
        if temperature_c <= p.temperature_warn_c:
            return 1.0, self.shutdown
        x = (temperature_c - p.temperature_warn_c) / (p.temperature_limit_c - p.temperature_warn_c)
        return max(p.derate_min_fraction, 1.0 - (1.0 - p.derate_min_fraction) * min(x, 1.0)), self.shutdown
