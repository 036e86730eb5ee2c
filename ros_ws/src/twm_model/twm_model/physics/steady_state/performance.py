"""Performance metrics and the loss breakdown of a solved operating point (thesis 2.2.6, 5.6).

All powers are time averages over a period [W], computed from the frequency-domain states by Parseval's
theorem (2.72) except the contact losses, which come from the time-domain contact march (5.34)-(5.36).
"""

from dataclasses import dataclass, fields

import numpy as np


@dataclass(frozen=True)
class Losses:
    """Loss breakdown (5.40) [W]: dielectric, stator, rotor, polymer normal and shear, friction (the six-way
    breakdown), plus the coupling term of a complex Θ̃ and the numerical damping.

    Attributes
    ----------
    dielectric : float
        ½ Re(iω Vᴴ C_p V) (5.21): loss tangent of the permittivity.
    piezoelectric : float
        The electrical power the coupling draws (2.74) minus the mechanical power it delivers (5.23),
        -ω Re(Vᴴ (Im Θ̃)ᵀ Z) (:func:`piezoelectric_power`). Zero with the measured stator damping (real Θ̃). With
        the material damping (d31 = d31'(1 - i/Q_p), 2.7) it is the cross term of the piezoceramic's loss form:
        negative above resonance, where the motors run; only its sum with the ceramic's elastic (in ``stator``)
        and dielectric losses is never negative.
    stator, rotor : float
        Vibration damping ½ Re((iωZ)ᴴ Λ Z) of stator (5.24) and rotor(s) (5.28).
    polymer_normal, polymer_shear, friction : float
        Polymer deformation and slip losses (5.34)-(5.36), all contact faces.
    numerical : float
        γ_ω Ω² of the convergence aid in (2.66); negligible by construction.
    """

    dielectric: float
    piezoelectric: float
    stator: float
    rotor: float
    polymer_normal: float
    polymer_shear: float
    friction: float
    numerical: float = 0.0

    @property
    def total(self):
        """Sum of all losses [W]."""
        return sum(getattr(self, f.name) for f in fields(self))

    def as_dict(self):
        """Losses by name [W]."""
        return {f.name: getattr(self, f.name) for f in fields(self)}


def parseval_power(x, y):
    """Time average of x(t)ᵀ y(t) from Fourier coefficients, ½ Re Σ_n X⁽ⁿ⁾ᴴ Y⁽ⁿ⁾ (Parseval, 2.72).

    Parameters
    ----------
    x, y : ndarray, shape (n_harmonics, n) or (n,), complex
        Coefficients of harmonics n ≥ 1 in the convention x(t) = Re Σ X⁽ⁿ⁾ e^{inωt} (2.62).
    """
    return 0.5 * float(np.real(np.vdot(np.asarray(x), np.asarray(y))))


def _rate(omega, orders, coefficients):
    """Coefficients of the time derivative, inω X⁽ⁿ⁾, with harmonics along the first axis."""
    coefficients = np.atleast_2d(coefficients)
    return 1j * omega * np.asarray(orders, float)[:, None] * coefficients


def dielectric_power(omega, voltage, capacitance, orders=(1,)):
    """Dielectric loss ½ Re Σ Vᴴ C_p (inω V) (5.21), diagonal C_p [W]."""
    return parseval_power(voltage, _rate(omega, orders, capacitance * np.atleast_2d(voltage)))


def electromechanical_power(omega, voltage, theta, modal, orders=(1,)):
    """Electrical power drawn through the coupling, ½ Re Σ Vᴴ Θ̃ᵀ (inω Z) (5.18, 5.20) [W]."""
    return parseval_power(voltage, _rate(omega, orders, np.atleast_2d(modal) @ theta))


def piezoelectric_power(omega, voltage, theta, modal, orders=(1,)):
    """P_em (5.20) minus the coupling work (5.23): -ω Σ n Re(V⁽ⁿ⁾ᴴ (Im Θ̃)ᵀ Z⁽ⁿ⁾) [W], exactly 0 for a real Θ̃."""
    rate = np.asarray(orders, float)[:, None] * (np.atleast_2d(modal) @ np.asarray(theta).imag)
    return -float(omega * np.real(np.vdot(np.atleast_2d(voltage), rate)))


def coupling_work(omega, voltage, theta, modal, orders=(1,)):
    """Mechanical power the drive forcing delivers, ½ Re Σ (inω Z)ᴴ Θ̃ V (5.23) [W]."""
    return parseval_power(_rate(omega, orders, modal), np.atleast_2d(voltage) @ theta.T)


def vibration_power(omega, eigenvalues, modal, orders=(1,)):
    """Modal damping loss ½ Re Σ (inω Z)ᴴ Λ Z (5.24, 5.28), diagonal Λ [W]."""
    return parseval_power(_rate(omega, orders, modal), eigenvalues * np.atleast_2d(modal))


def currents(omega, voltage, theta, capacitance, modal, orders=(1,)):
    """Array currents I⁽ⁿ⁾ = inω(Θ̃ᵀ Z⁽ⁿ⁾ + C_p V⁽ⁿ⁾) (2.74) [A, complex peak], shape (n_harmonics, n_arrays)."""
    return _rate(omega, orders, np.atleast_2d(modal) @ theta + capacitance * np.atleast_2d(voltage))


def sensor_voltage(theta_sensor, c_sensor, modal):
    """Open-circuit sensor-electrode voltage from (2.61) with q = 0: -Θ̃_sᵀ Z / C_s [V, complex peak].

    ``modal`` may carry harmonics along its first axis; the result then does too.
    """
    return -(np.asarray(modal) @ theta_sensor) / c_sensor
