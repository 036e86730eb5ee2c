"""Injected drive-electronics faults and what they do to the driver's own measurements and output.

A fault is a condition of the emulated electronics (a wire, the supply, an amplifier phase), injected or
cleared through the node's ``inject_fault`` service. This module holds the conditions and applies them:

* sensor disconnected: the sensor input reads only pick-up noise (``protection.sensor_open_noise_v``) with a
  random phase, instead of the stator's sensor-electrode voltage;
* sensor noisy: complex Gaussian noise of standard deviation ``magnitude`` [V] is added to the sensor phasor
  (amplitude and phase both suffer);
* supply sag: the DC source drops to (1 - magnitude) of nominal (see :mod:`.output_stage`);
* phase lost: one amplifier phase (magnitude 0: A, 1: B) is open. Its output is 0 V (the DriveCommand
  carries 0 V for it: an open array cannot be expressed, 0 V is the nearest case) and the driver's own
  current sense of that phase, in series with the open output, reads 0 A;
* amplifier fault: the amplifier has tripped (over-current / desaturation): no output until cleared.

Detection (what the driver concludes from the corrupted measurements) lives in :mod:`.core` and
:mod:`.protections`; the conditions here never tell the control logic directly which fault is present.
"""

import math
from dataclasses import dataclass

import numpy as np

from .constants import Injection


@dataclass(slots=True)
class Measurement:
    """What the driver's inputs read at one sample (after any injected fault)."""

    sensor_available: bool
    sensor_amplitude: float
    sensor_phase: float
    current_a: float
    current_b: float
    current_phase_a: float
    current_phase_b: float
    input_power: float


class FaultConditions:
    """The injected fault conditions; deterministic (seeded) noise."""

    def __init__(self, seed=0, open_noise_v=0.02):
        self.rng = np.random.default_rng(seed)
        self.open_noise_v = open_noise_v
        self.sensor_disconnected = False
        self.sensor_noise_v = 0.0
        self.supply_sag = 0.0
        self.lost_phase = None  # None, 0 (A) or 1 (B)
        self.amplifier_tripped = False

    def inject(self, kind, active, magnitude):
        """Apply an InjectFault request; returns (success, message)."""
        try:
            kind = Injection(int(kind))
        except ValueError:
            return False, f"unknown fault {kind}"
        if not math.isfinite(magnitude):
            return False, "magnitude must be finite"
        if kind is Injection.SENSOR_DISCONNECTED:
            self.sensor_disconnected = bool(active)
            return True, f"sensor electrode {'disconnected' if active else 'reconnected'}"
        if kind is Injection.SENSOR_NOISY:
            if active and magnitude <= 0.0:
                return False, "sensor noise needs magnitude > 0 (noise std [V])"
            self.sensor_noise_v = float(magnitude) if active else 0.0
            return True, f"sensor noise std {self.sensor_noise_v:g} V"
        if kind is Injection.SUPPLY_SAG:
            if active and not 0.0 <= magnitude <= 1.0:
                return False, "supply sag magnitude is the fraction lost, 0..1"
            self.supply_sag = float(magnitude) if active else 0.0
            return True, f"supply at {100.0 * (1.0 - self.supply_sag):g} % of nominal"
        if kind is Injection.PHASE_LOST:
            if active and magnitude not in (0.0, 1.0):
                return False, "phase lost magnitude is 0 (phase A) or 1 (phase B)"
            self.lost_phase = int(magnitude) if active else None
            return True, f"phase {'AB'[int(magnitude)]} open" if active else "both phases connected"
        self.amplifier_tripped = bool(active)
        return True, "amplifier tripped" if active else "amplifier trip cleared"

    def measure(self, fb):
        """The driver's reading of a :class:`~.core.Feedback` under the present conditions."""
        available = bool(fb.sensor_available)
        amp, ph = float(fb.sensor_amplitude), float(fb.sensor_phase)
        if self.sensor_disconnected:
            z = self.open_noise_v * (self.rng.standard_normal() + 1j * self.rng.standard_normal()) / math.sqrt(2)
            available, amp, ph = True, abs(z), math.atan2(z.imag, z.real)  # the input still reads something
        elif self.sensor_noise_v > 0.0 and available and math.isfinite(amp) and math.isfinite(ph):
            n = self.sensor_noise_v * (self.rng.standard_normal() + 1j * self.rng.standard_normal()) / math.sqrt(2)
            z = amp * complex(math.cos(ph), math.sin(ph)) + n
            amp, ph = abs(z), math.atan2(z.imag, z.real)
        ia, ib = float(fb.current_amplitude_a), float(fb.current_amplitude_b)
        if self.lost_phase == 0:
            ia = 0.0
        elif self.lost_phase == 1:
            ib = 0.0
        return Measurement(available, amp, ph, ia, ib, float(fb.current_phase_a), float(fb.current_phase_b),
                           float(fb.input_power))
