"""Protections: resonance estimate and frequency floor, pull-out detection, thermal derating, debouncing.

Everything here works on what the driver measures (sensor electrode, phase currents, the motor's
temperature sensor, the optional encoder) and on its own output.
"""

import math

from .signals import DecayingPeak, LowPass


class Debounce:
    """True once ``condition`` has held for ``hold`` seconds without interruption."""

    def __init__(self, hold):
        self.hold = hold
        self.elapsed = 0.0

    def reset(self):
        self.elapsed = 0.0

    def update(self, condition, dt):
        self.elapsed = self.elapsed + dt if condition else 0.0
        return condition and self.elapsed >= self.hold - 1e-12


def thermal_scale(cfg, temperature_c):
    """Frequency scale of the motor at ``temperature_c`` relative to the reference temperature (1 if unknown)."""
    f = cfg.frequency
    if not math.isfinite(temperature_c):
        return 1.0
    return 1.0 + f.temp_coeff_per_k * (temperature_c - f.reference_temperature_c)


class ResonanceEstimator:
    """The driver's estimate of the (loaded, nonlinear) stator resonance, i.e. where pull-out happens.

    Sources, newest wins:

    * prior: ``frequency.nominal_resonance_hz`` (factory value at the reference temperature), scaled with
      the motor temperature sensor by ``frequency.temp_coeff_per_k``;
    * sweep history: below resonance the sensor-to-drive gain g of these motors rises like 1/(f - f_r), so
      1/g is nearly linear in f. A least-squares line through the last sweep samples gives f_r (where
      1/g reaches 0) and the curve constant K; while tracking, f_r = f - K/g follows the operating point;
    * pull-out: the frequency where the sensor amplitude collapsed is where the curve jumps at that
      temperature. Learned pull-outs are kept: the estimate is never below the highest one.

    Estimates are stored at the reference temperature and scaled to the present one.
    """

    N_FIT = 40

    def __init__(self, cfg):
        self.cfg = cfg
        self.samples = []  # (f, 1/g) of the present sweep
        self.k = math.nan  # curve constant K [Hz] (g = K / (f - f_r))
        self.ref_hz = cfg.frequency.nominal_resonance_hz  # estimate referred to the reference temperature
        self.source = "prior"
        self.pullout_ref_hz = -math.inf  # highest learned pull-out, at the reference temperature
        self.smooth = LowPass(1.0)

    def start_sweep(self):
        self.samples = []

    def add_sweep_sample(self, f, gain):
        if gain > 0.0 and math.isfinite(gain):
            self.samples.append((f, 1.0 / gain))
            del self.samples[: -self.N_FIT]

    def end_sweep(self, temperature_c):
        """Fit the sweep; returns True when it gave a plausible estimate."""
        pts = self.samples
        self.samples = []
        if len(pts) < 8:
            return False
        n = len(pts)
        mf = sum(p[0] for p in pts) / n
        my = sum(p[1] for p in pts) / n
        sff = sum((p[0] - mf) ** 2 for p in pts)
        if sff <= 0.0:
            return False
        slope = sum((p[0] - mf) * (p[1] - my) for p in pts) / sff
        if slope <= 0.0:
            return False
        f_r = mf - my / slope
        lo = self.cfg.frequency.band_hz[0] - 3000.0
        if not lo < f_r < min(p[0] for p in pts):
            return False
        self.k = 1.0 / slope
        self.ref_hz = f_r / thermal_scale(self.cfg, temperature_c)
        self.smooth.reset(self.ref_hz)
        self.source = "sweep"
        return True

    def track(self, f, gain, temperature_c, dt):
        """Follow the operating point while tracking (needs a sweep fit)."""
        if not (math.isfinite(self.k) and gain > 0.0 and math.isfinite(gain)):
            return
        f_r = f - self.k / gain
        if f_r >= f:
            return
        self.ref_hz = self.smooth.update(f_r / thermal_scale(self.cfg, temperature_c), dt)

    def pullout(self, f, temperature_c):
        self.pullout_ref_hz = max(self.pullout_ref_hz, f / thermal_scale(self.cfg, temperature_c))
        self.k = math.nan  # the sweep fit is no longer trusted; the next sweep refits it

    @property
    def effective_source(self):
        return "pullout" if self.pullout_ref_hz >= self.ref_hz else self.source

    def estimate(self, temperature_c):
        return max(self.ref_hz, self.pullout_ref_hz) * thermal_scale(self.cfg, temperature_c)

    def floor(self, temperature_c, lowest_stable_hz):
        """Lowest frequency allowed now: band, lowest stable frequency, resonance + margin [Hz]."""
        f = self.cfg.frequency
        scale = thermal_scale(self.cfg, temperature_c)
        candidates = [f.band_hz[0], self.estimate(temperature_c) + f.floor_margin_hz]
        if lowest_stable_hz > 0.0:
            candidates.append(lowest_stable_hz * scale)
        return min(max(candidates), f.start_hz)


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
