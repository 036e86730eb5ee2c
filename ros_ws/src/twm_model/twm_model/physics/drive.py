"""The drive voltages applied to the two electrode arrays (thesis 2.2.5)."""

from dataclasses import dataclass, field

import numpy as np


@dataclass(frozen=True)
class Drive:
    """Periodic two-phase drive.

    Phase A's fundamental is v_a(t) = amplitude_a cos(ωt), phase B's v_b(t) = amplitude_b cos(ωt + phase_b).

    Attributes
    ----------
    amplitude_a, amplitude_b : float
        Fundamental voltage amplitudes [V peak].
    frequency : float
        Drive frequency [Hz].
    phase_b : float
        Phase of B relative to A [rad].
    harmonics : tuple of (order, amplitude_a, phase_a, amplitude_b, phase_b)
        Optional odd voltage harmonics [-, V, rad, V, rad]; phases relative to A's fundamental at t = 0.
    """

    amplitude_a: float
    amplitude_b: float
    frequency: float
    phase_b: float = np.pi / 2
    harmonics: tuple = field(default=())

    def __post_init__(self):
        values = (self.amplitude_a, self.amplitude_b, self.frequency, self.phase_b)
        if not all(np.isfinite(v) for v in values):
            raise ValueError(f"drive values must be finite, got {values}")
        if self.amplitude_a < 0 or self.amplitude_b < 0:
            raise ValueError("drive amplitudes must be >= 0 V")
        if self.frequency <= 0:
            raise ValueError("drive frequency must be > 0 Hz")
        for h in self.harmonics:
            if len(h) != 5 or int(h[0]) != h[0] or h[0] < 2 or not all(np.isfinite(h)):
                raise ValueError(f"harmonic entries are (order>=2, amp_a, phase_a, amp_b, phase_b), got {h}")

    @classmethod
    def symmetric(cls, amplitude, frequency, direction=1):
        """Equal amplitudes in quadrature: phase_b = +π/2 for direction +1, -π/2 for -1."""
        return cls(amplitude, amplitude, frequency, np.pi / 2 if direction >= 0 else -np.pi / 2)

    @property
    def omega(self):
        """Drive angular frequency [rad/s]."""
        return 2.0 * np.pi * self.frequency

    def phasors(self, order=1):
        """Complex voltage amplitudes (V_A, V_B) of harmonic ``order`` [V] (convention of 2.62)."""
        if order == 1:
            return np.array([self.amplitude_a, self.amplitude_b * np.exp(1j * self.phase_b)])
        for n, amp_a, ph_a, amp_b, ph_b in self.harmonics:
            if n == order:
                return np.array([amp_a * np.exp(1j * ph_a), amp_b * np.exp(1j * ph_b)])
        return np.zeros(2, complex)

    @property
    def orders(self):
        """Harmonic orders present, fundamental first."""
        return (1,) + tuple(int(h[0]) for h in self.harmonics)
