"""Lumped thermal model of the motor: stator, rotor and housing nodes heated by the computed losses.

Heat paths (thermal conductances G [W/K]):

    stator ──G_sh── housing ──G_ha── ambient          (natural convection and radiation of the housing)
      │  ╲                │
    G_sr   G_sa·c       G_rh                           (c = 1 with forced air, 0 without)
      │      ╲            │
    rotor ──G_ra·c── cooling air (inlet temperature T_air)
      └─────────────G_rh──┘ (rotor to housing through the preload spring, shaft and bearing)

The stator node takes the electrical (dielectric, piezoelectric) and stator vibration losses and half of
the friction heat; the rotor node (with its polymer layer) the rotor vibration, the polymer deformation
losses and the other half of the friction heat (friction heat splits between the sliding surfaces).
Forced air, as in the thesis's test stand (3.4.2), blows over stator and rotor.

Temperatures are in kelvin. The network is integrated exactly for piecewise-constant heat input
(matrix exponential of the 3x3 system), so any time step is stable.
"""

from dataclasses import dataclass

import numpy as np

STATOR, ROTOR, HOUSING = range(3)


@dataclass(frozen=True)
class ThermalParameters:
    """Capacities [J/K] and conductances [W/K] of the network (module docstring).

    Attributes
    ----------
    c_stator, c_rotor, c_housing : float
        Heat capacities of the three nodes [J/K].
    g_stator_housing, g_rotor_housing, g_stator_rotor : float
        Internal conductances [W/K].
    g_housing_ambient : float
        Housing to ambient, natural convection and radiation [W/K].
    g_stator_air, g_rotor_air : float
        Stator and rotor to the cooling air when forced-air cooling is on [W/K].
    """

    c_stator: float
    c_rotor: float
    c_housing: float
    g_stator_housing: float
    g_rotor_housing: float
    g_stator_rotor: float
    g_housing_ambient: float
    g_stator_air: float
    g_rotor_air: float

    def __post_init__(self):
        for name, value in self.__dict__.items():
            if not (np.isfinite(value) and value > 0):
                raise ValueError(f"thermal parameter {name} must be finite and > 0, got {value}")

    @classmethod
    def from_mapping(cls, data, where="thermal"):
        """From a mapping of the attribute names (a preset's ``thermal`` section); errors name the field."""
        if not isinstance(data, dict):
            raise ValueError(f"{where}: must be a mapping of {', '.join(cls.__dataclass_fields__)}")
        values = {}
        for k in cls.__dataclass_fields__:
            if k not in data:
                raise ValueError(f"{where}.{k}: missing")
            try:
                values[k] = float(data[k])
            except (TypeError, ValueError):
                raise ValueError(f"{where}.{k}: must be a number, got {data[k]!r}") from None
            if not (np.isfinite(values[k]) and values[k] > 0):
                raise ValueError(f"{where}.{k}: must be finite and > 0, got {data[k]!r}")
        return cls(**values)


def load_parameters(preset):
    """The ``thermal`` section of a loaded preset (:func:`~.presets.load_preset`)."""
    from ..structure.presets import preset_mapping

    return ThermalParameters.from_mapping(preset_mapping(preset).get("thermal"), f"{preset.name}.thermal")


def heat_split(losses):
    """Heat into (stator, rotor) [W] from a loss breakdown (:class:`~.performance.Losses` fields)."""
    stator = losses.dielectric + losses.piezoelectric + losses.stator + 0.5 * losses.friction
    rotor = losses.rotor + losses.polymer_normal + losses.polymer_shear + 0.5 * losses.friction
    return stator, rotor


class ThermalNetwork:
    """The three-node network with an ambient and a cooling-air boundary.

    Parameters
    ----------
    params : ThermalParameters
    ambient : float
        Ambient temperature [K].
    forced_air : bool
        Forced-air cooling on.
    air_temperature : float, optional
        Cooling-air inlet temperature [K]; default the ambient.
    """

    def __init__(self, params, ambient, forced_air=False, air_temperature=None):
        self.params = params
        self.temperatures = np.full(3, float(ambient))
        self._ambient = float(ambient)
        self._forced = bool(forced_air)
        self._air = float(ambient if air_temperature is None else air_temperature)
        self._cache = {}

    @property
    def ambient(self):
        return self._ambient

    @property
    def forced_air(self):
        return self._forced

    @property
    def air_temperature(self):
        return self._air

    def set_boundary(self, ambient=None, forced_air=None, air_temperature=None):
        """Change ambient [K], cooling on/off or the cooling-air temperature [K] from now on."""
        if ambient is not None:
            self._ambient = float(ambient)
        if forced_air is not None:
            self._forced = bool(forced_air)
        if air_temperature is not None:
            self._air = float(air_temperature)

    def reset(self, temperature=None):
        """All nodes to ``temperature`` [K] (default the ambient)."""
        self.temperatures[:] = self._ambient if temperature is None else temperature

    def _system(self):
        """Conductance matrix G (dT/dt = C⁻¹(q - G T + g_b T_b)) and boundary coupling for the cooling state."""
        p = self.params
        c = 1.0 if self._forced else 0.0
        g = np.zeros((3, 3))
        for a, b, value in ((STATOR, HOUSING, p.g_stator_housing), (ROTOR, HOUSING, p.g_rotor_housing),
                            (STATOR, ROTOR, p.g_stator_rotor)):
            g[a, a] += value
            g[b, b] += value
            g[a, b] -= value
            g[b, a] -= value
        to_ambient = np.array([0.0, 0.0, p.g_housing_ambient])
        to_air = c * np.array([p.g_stator_air, p.g_rotor_air, 0.0])
        g += np.diag(to_ambient + to_air)
        return g, to_ambient, to_air

    def _propagator(self, dt):
        """Φ = e^{A dt} and ∫0^dt e^{A s} ds C⁻¹ of A = -C⁻¹G, exactly, from the eigenpairs of the symmetric
        C^-½ G C^-½ (G symmetric, C diagonal: A is similar to it; every rate λ > 0, every node reaches ambient)."""
        key = (self._forced, dt)
        if key not in self._cache:
            p = self.params
            g, to_ambient, to_air = self._system()
            cap = np.array([p.c_stator, p.c_rotor, p.c_housing])
            s = 1.0 / np.sqrt(cap)
            rates, v = np.linalg.eigh(g * s[:, None] * s[None, :])
            left, right = s[:, None] * v, v.T / s[None, :]  # C^-½ V and Vᵀ C^½
            phi = (left * np.exp(-rates * dt)) @ right
            integral = (left * (-np.expm1(-rates * dt) / rates)) @ right
            self._cache[key] = (phi, integral / cap[None, :], to_ambient, to_air)
        return self._cache[key]

    def step(self, heat, dt):
        """Advance by ``dt`` [s] with heat input ``heat`` = (stator, rotor) [W] held constant."""
        phi, integral, to_ambient, to_air = self._propagator(float(dt))
        source = np.array([heat[0], heat[1], 0.0]) + to_ambient * self._ambient + to_air * self._air
        self.temperatures = phi @ self.temperatures + integral @ source
        return self.temperatures

    def steady_state(self, heat):
        """Temperatures [K] the network settles to under constant ``heat`` = (stator, rotor) [W]."""
        g, to_ambient, to_air = self._system()
        source = np.array([heat[0], heat[1], 0.0]) + to_ambient * self._ambient + to_air * self._air
        return np.linalg.solve(g, source)

    def time_constants(self):
        """Time constants of the network [s], slowest first."""
        p = self.params
        g, _, _ = self._system()
        cap = np.array([p.c_stator, p.c_rotor, p.c_housing])
        rates = np.linalg.eigvals(g / cap[:, None]).real
        return np.sort(1.0 / rates)[::-1]

