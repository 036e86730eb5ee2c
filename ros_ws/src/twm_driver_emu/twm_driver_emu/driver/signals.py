"""Small signal-processing blocks of the driver: filters, the encoder, a PI controller, rate limits."""

import itertools
import math
from collections import deque


def clamp(x, lo, hi):
    """``min(max(x, lo), hi)``, the same in every case (NaN, signed zeros), at a fraction of its cost."""
    x = lo if lo > x else x
    return hi if hi < x else x


def rate_limit(current, target, max_rate, dt):
    """Move ``current`` toward ``target`` by at most ``max_rate * dt`` (the ``clamp`` of ``target``)."""
    step = max_rate * dt
    lo, hi = current - step, current + step
    target = lo if lo > target else target
    return hi if hi < target else target


def wrap(angle):
    """Angle in (-pi, pi]."""
    a = math.fmod(angle + math.pi, 2.0 * math.pi)
    if a <= 0.0:
        a += 2.0 * math.pi
    return a - math.pi


class LowPass:
    """First-order low-pass, exact for a held input: y += (1 - exp(-dt/tau)) (x - y)."""

    def __init__(self, tau):
        self.tau = tau
        self.value = math.nan

    def reset(self, value=math.nan):
        self.value = value

    def update(self, x, dt):
        if not math.isfinite(x):
            return self.value
        if not math.isfinite(self.value) or self.tau <= 0.0:
            self.value = x
        else:
            self.value += (1.0 - math.exp(-dt / self.tau)) * (x - self.value)
        return self.value


class Scatter:
    """Noise of a sampled signal: the standard deviation estimated from its second differences,
    d = x_k - 2 x_(k-1) + x_(k-2) with var(d) = 6 sigma^2 for white noise, low-passed with ``tau`` [s]. A steady
    signal, a ramp or a slow curve gives none; each d^2 is clipped at 16x the estimate plus (2 % of the signal)^2,
    so that a single step of the signal counts little."""

    def __init__(self, tau):
        self.var = LowPass(tau)
        self.prev = (math.nan, math.nan)

    def reset(self):
        self.var.reset()
        self.prev = (math.nan, math.nan)

    @property
    def std(self):
        return math.sqrt(self.var.value) if math.isfinite(self.var.value) else 0.0

    def update(self, x, dt):
        """Add the sample ``x`` taken ``dt`` [s] after the last one; returns the estimate."""
        p1, p2 = self.prev
        if math.isfinite(x) and math.isfinite(p1) and math.isfinite(p2) and dt > 0.0:
            d2 = (x - 2.0 * p1 + p2) ** 2 / 6.0
            var = self.var.value if math.isfinite(self.var.value) else 0.0
            self.var.update(min(d2, 16.0 * var + (0.02 * x) ** 2), dt)
        self.prev = (x, p1)
        return self.std


class PhasorLowPass:
    """Low-pass of a phasor amplitude*e^{i phase}: filters amplitude and phase together, robust to wrapping."""

    def __init__(self, tau):
        self.tau = tau
        self.value = complex(math.nan, math.nan)

    def reset(self):
        self.value = complex(math.nan, math.nan)

    @property
    def amplitude(self):
        return abs(self.value) if math.isfinite(self.value.real) else math.nan

    def polar(self):
        """(amplitude, phase [rad]) of the filtered phasor; NaN before the first sample."""
        z = self.value
        if math.isfinite(z.real):
            return abs(z), math.atan2(z.imag, z.real)
        return math.nan, math.nan

    def update(self, amplitude, phase, dt):
        if not (math.isfinite(amplitude) and math.isfinite(phase)):
            return self.value
        z = amplitude * complex(math.cos(phase), math.sin(phase))
        if not math.isfinite(self.value.real) or self.tau <= 0.0:
            self.value = z
        else:
            self.value += (1.0 - math.exp(-dt / self.tau)) * (z - self.value)
        return self.value


class Encoder:
    """Quadrature encoder on the shaft: quantised position, speed by differentiation and low-pass.

    The driver gets only the shaft angle (as an encoder would give it); speed is its own estimate.
    """

    def __init__(self, counts_per_rev, tau):
        self.resolution = 2.0 * math.pi / counts_per_rev
        self.filter = LowPass(tau)
        self.last = None  # (t, counts)
        self.speed = math.nan

    def reset(self):
        self.filter.reset()
        self.last = None
        self.speed = math.nan

    def update(self, t, position):
        if not math.isfinite(position):
            return self.speed
        counts = math.floor(position / self.resolution)
        if self.last is not None and t > self.last[0]:
            dt = t - self.last[0]
            raw = (counts - self.last[1]) * self.resolution / dt
            self.speed = self.filter.update(raw, dt)
        elif self.last is None:
            self.speed = math.nan
        if self.last is None or t > self.last[0]:
            self.last = (t, counts)
        return self.speed


class PI:
    """PI controller with output clamping and conditional integration (anti-windup)."""

    def __init__(self, kp, ki, lo, hi):
        self.kp, self.ki, self.lo, self.hi = kp, ki, lo, hi
        self.integral = 0.0

    def reset(self, output):
        """Bumpless start: the integrator takes the value that gives ``output`` at zero error."""
        self.integral = clamp(output, self.lo, self.hi)

    def update(self, error, dt):
        proposed = self.integral + self.ki * error * dt
        out = proposed + self.kp * error
        if out > self.hi and error > 0 or out < self.lo and error < 0:
            proposed = self.integral  # saturated and pushing further: hold the integrator
        self.integral = clamp(proposed, self.lo, self.hi)
        return clamp(self.integral + self.kp * error, self.lo, self.hi)


class DecayingPeak:
    """Largest value (with its tag) seen within the last ``window`` seconds.

    It keeps the samples within the window that are larger than every later one, so their values fall
    strictly and the first is the peak. While their times rise (samples in time order, the normal case) the
    window drops a prefix and a new sample drops the smaller ones at the end, in constant time per sample;
    otherwise each call filters all of them.
    """

    def __init__(self, window):
        self.window = window
        self.reset()

    def reset(self):
        self.samples = deque()  # (t, value, tag)
        self.in_order = True  # the samples' times are finite and non-decreasing

    def add(self, t, value, tag):
        if not math.isfinite(value):
            return
        start = t - self.window
        samples = self.samples
        if self.in_order and math.isfinite(start):
            while samples and samples[0][0] < start:
                samples.popleft()
            while samples and samples[-1][1] <= value:
                samples.pop()
            samples.append((t, value, tag))
            if len(samples) > 1 and samples[-2][0] > t:
                self.in_order = False
        else:
            samples = deque(s for s in samples if s[0] >= start and s[1] > value)
            samples.append((t, value, tag))
            self._keep(samples)

    def peak(self, t):
        start = t - self.window
        samples = self.samples
        if self.in_order and math.isfinite(start):
            while samples and samples[0][0] < start:
                samples.popleft()
        else:
            samples = deque(s for s in samples if s[0] >= start)
            self._keep(samples)
        return samples[0] if samples else None

    def _keep(self, samples):
        self.samples = samples
        self.in_order = (all(math.isfinite(s[0]) for s in samples)
                         and all(a[0] <= b[0] for a, b in itertools.pairwise(samples)))
