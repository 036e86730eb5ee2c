"""Per-motor driver configuration: the data files ``twm_driver_emu/config/<preset>.yaml``.

A configuration is what a drive-electronics designer fixes for one motor type: output limits and slew
rates, the supply, the start and floor frequencies, the factory calibration of the sensor-electrode
amplitude against speed, loop gains and protection thresholds. Every leaf is addressable by a dotted name
``section.key`` (``tracking.amplitude_gain_hz_per_s``), which is also the driver node's parameter name, so any
value can be overridden at start-up or changed at run time (:meth:`DriverConfig.with_overrides`).

Nothing here is motor physics: the numbers are settings and calibrations of the electronics, some of them
measured on the motor model at nominal conditions (each file says which and how).
"""

import dataclasses
import pathlib
from dataclasses import dataclass, field

import yaml

from twm_interface import Refused, did_you_mean

from .settings import SETTINGS

CONFIG_DIR = pathlib.Path(__file__).resolve().parents[1] / "config"
SCHEMA = "twm-driver-config/1"


@dataclass(frozen=True)
class FrequencyConfig:
    band_hz: tuple = (38500.0, 45000.0)  # the motor preset's allowed drive band [Hz]
    start_hz: float = 44000.0  # start-up and pull-out-recovery frequency, above resonance [Hz]
    sweep_rate_hz_per_s: float = 2000.0  # start-up sweep rate [Hz/s]
    slew_hz_per_s: float = 4000.0  # rate limit of the tracking loops [Hz/s]
    temp_coeff_per_k: float = -4.0e-4  # thermal compensation of floor and resonance estimate [1/K]
    reference_temperature_c: float = 30.0  # temperature the frequencies below refer to [degC]
    nominal_resonance_hz: float = 39200.0  # pull-out (jump-down) frequency at the reference temperature [Hz]
    floor_margin_hz: float = 150.0  # floor above the resonance estimate [Hz]
    default_fixed_hz: float = 40800.0  # fixed frequency when a command gives none [Hz]


@dataclass(frozen=True)
class OutputConfig:
    rated_voltage_rms: float = 100.0  # nameplate drive voltage [V rms]
    voltage_peak: float = 150.0  # working output amplitude [V peak] (measured 5-10 % above rated, 4.1)
    voltage_limit_peak: float = 160.0  # largest amplitude the stage can be commanded to [V peak]
    min_voltage_peak: float = 20.0  # smallest amplitude the speed-via-amplitude loop uses [V peak]
    amplitude_slew_v_per_s: float = 1500.0  # [V/s]
    phase_slew_rad_per_s: float = 30.0  # [rad/s]
    min_phase_rad: float = 0.15  # smallest |phase_b| the speed-via-phase loop uses [rad]
    current_limit_a: float = 1.5  # peak phase current where the stage folds back [A]
    current_trip_a: float = 3.0  # peak phase current that trips the amplifier [A]
    output_resistance_ohm: float = 3.0  # output stage + transformer winding resistance (losses) [ohm]


@dataclass(frozen=True)
class SupplyConfig:
    voltage_v: float = 24.0  # nominal DC supply [V]
    internal_resistance_ohm: float = 0.3  # supply + wiring [ohm]
    current_limit_a: float = 3.0  # supply current limit [A]
    efficiency: float = 0.85  # amplifier efficiency [-]
    quiescent_power_w: float = 2.0  # logic, oscillator, gate drive [W]
    boost_gain: float = 6.9  # peak output volts per bus volt at full modulation [-]
    undervoltage_warn_fraction: float = 0.9  # bus below this fraction of nominal: SUPPLY_SAG warning
    undervoltage_trip_fraction: float = 0.5  # below this: undervoltage lockout (output off)
    undervoltage_release_fraction: float = 0.6  # lockout releases above this


@dataclass(frozen=True)
class TrackingConfig:
    # Factory calibration at output.voltage_peak, no load, the reference temperature: no-load speed [rad/s]
    # against the sensor amplitude [V peak] (amplitude hold: speed_setpoint -> amplitude target) and against
    # the sensor phase shift from its start-frequency value [rad] (phase lock: speed_setpoint -> phase target;
    # non-increasing, flat where the phase turns back near resonance).
    calibration_speed_rad_s: tuple = (0.0, 10.0, 20.0, 30.0)
    calibration_sensor_v: tuple = (0.0, 35.0, 62.0, 93.0)
    calibration_phase_shift_rad: tuple = (0.0, -0.1, -0.29, -0.29)
    rated_speed_rad_s: float = 25.0  # no-load speed at the rated frequency [rad/s]
    stop_below_rad_s: float = 0.05  # setpoints below this idle the output (motor holds by friction)
    amplitude_gain_hz_per_s: float = 3000.0  # integral gain of the amplitude hold per unit relative error
    sweep_done_fraction: float = 1.0  # sweep ends when sensor amplitude >= this x target
    sensor_filter_s: float = 0.02  # sensor low-pass time constant [s]
    noisy_filter_s: float = 0.2  # time constant when the sensor is flagged noisy [s]
    noisy_gain_factor: float = 0.3  # amplitude/phase loop gain factor when noisy
    phase_gain_hz_per_s_per_rad: float = 3000.0  # integral gain of the phase lock [Hz/s per rad]


@dataclass(frozen=True)
class SpeedLoopConfig:
    encoder_counts_per_rev: int = 16384  # quadrature counts per revolution
    speed_filter_s: float = 0.02  # speed low-pass time constant [s]
    kp_frequency_hz: float = 20.0  # [Hz per rad/s]
    ki_frequency_hz: float = 300.0  # [Hz per rad/s per s]
    kp_phase_rad: float = 0.02  # [rad per rad/s]
    ki_phase_rad: float = 0.5  # [rad per rad/s per s]
    kp_amplitude_v: float = 1.0  # [V per rad/s] (sensor V under amplitude hold, drive V otherwise)
    ki_amplitude_v: float = 15.0  # [V per rad/s per s]


@dataclass(frozen=True)
class ProtectionConfig:
    pullout_gain_fraction: float = 0.5  # pull-out when sensor/drive gain falls below this x its recent peak
    pullout_window_s: float = 0.5  # window of that peak [s]
    pullout_hysteresis_hz: float = 20.0  # the peak only counts at frequencies above f - this [Hz]
    max_pullouts: int = 5  # more pull-outs than this within pullout_period_s: FAULT
    pullout_period_s: float = 60.0
    temperature_warn_c: float = 60.0  # derating starts [degC]
    temperature_limit_c: float = 75.0  # shutdown [degC]
    temperature_hysteresis_k: float = 5.0  # restart below limit - hysteresis [K]
    derate_min_fraction: float = 0.5  # target fraction just below the limit [-]
    stall_speed_rad_s: float = 0.3  # encoder: |speed| below this while driven counts as stalled
    stall_time_s: float = 1.0  # stall must last this long [s]
    stall_amplitude_fraction: float = 0.6  # no encoder: at the floor with amplitude below this x target
    sensor_open_ratio: float = 0.01  # sensor V per drive V below this: sensor disconnected
    sensor_open_time_s: float = 0.05
    sensor_open_noise_v: float = 0.02  # pick-up an open sensor input reads [V rms]
    noise_warn_fraction: float = 0.03  # sensor noise std above this x amplitude: SENSOR_NOISY
    vibration_limit_ratio: float = 1.5  # sensor amplitude above this x the largest calibrated one: STALL
    vibration_limit_time_s: float = 0.03  # ... for this long [s]
    instability_current_fraction: float = 0.02  # phase-current scatter above this x its amplitude: squeal
    instability_time_s: float = 0.2  # ... for this long [s]
    instability_margin_hz: float = 100.0  # the floor is raised this far above where it squealed [Hz]
    phase_loss_ratio: float = 0.3  # admittance of one phase below this x the other's: PHASE_LOST
    phase_loss_time_s: float = 0.05
    min_check_voltage_fraction: float = 0.3  # sensor/phase checks need drive above this x voltage_peak
    reversal_speed_rad_s: float = 0.5  # encoder: reversal waits for |speed| below this at zero output
    reversal_max_wait_s: float = 0.3  # ... or at most this long [s]


@dataclass(frozen=True)
class DriverConfig:
    preset: str = "usr60"
    description: str = ""
    sensor_electrode: bool = True
    rotor: str = ""
    # rotor name -> {"lowest_stable_hz": Hz, "<section.key>": override, ...}: rotor-specific settings
    rotors: dict = field(default_factory=dict)
    frequency: FrequencyConfig = field(default_factory=FrequencyConfig)
    output: OutputConfig = field(default_factory=OutputConfig)
    supply: SupplyConfig = field(default_factory=SupplyConfig)
    tracking: TrackingConfig = field(default_factory=TrackingConfig)
    speed_loop: SpeedLoopConfig = field(default_factory=SpeedLoopConfig)
    protection: ProtectionConfig = field(default_factory=ProtectionConfig)

    SECTIONS = ("frequency", "output", "supply", "tracking", "speed_loop", "protection")

    @property
    def lowest_stable_hz(self):
        """Lowest stable frequency of the selected rotor at the reference temperature [Hz] (0: none known)."""
        return float((self.rotors.get(self.rotor) or {}).get("lowest_stable_hz") or 0.0)

    def flat(self):
        """Every tunable leaf as {"section.key": value} (tuples as lists), in file order."""
        out = {}
        for sec in self.SECTIONS:
            for f in dataclasses.fields(getattr(self, sec)):
                v = getattr(getattr(self, sec), f.name)
                out[f"{sec}.{f.name}"] = list(v) if isinstance(v, tuple) else v
        return out

    def with_overrides(self, overrides):
        """A copy with ``{"section.key": value}`` replaced, each value checked against its declaration
        (:data:`~.settings.SETTINGS`), then the whole configuration (:meth:`validate`); raises
        :class:`~twm_interface.Refused` naming the key, the value and what is allowed (unknown keys with the
        nearest known one)."""
        sections = {sec: {} for sec in self.SECTIONS}
        for key, value in overrides.items():
            sec, _, name = key.partition(".")
            sections[sec][name] = SETTINGS.check(key, value)
        new = {sec: dataclasses.replace(getattr(self, sec), **vals) for sec, vals in sections.items() if vals}
        cfg = dataclasses.replace(self, **new)
        cfg.validate()
        return cfg

    def with_rotor(self, rotor):
        """The configuration for ``rotor``: its lowest stable frequency and its overrides applied."""
        rotor = rotor or self.rotor
        if rotor not in self.rotors:
            raise Refused("rotor", rotor, f"preset {self.preset} has the rotors {', '.join(self.rotors)}"
                          + did_you_mean(rotor, self.rotors))
        overrides = {k: v for k, v in (self.rotors[rotor] or {}).items() if k != "lowest_stable_hz"}
        return dataclasses.replace(self, rotor=rotor).with_overrides(overrides)

    def validate(self):
        """Check the relations between settings (each one's own range is checked where it is set); raises
        :class:`~twm_interface.Refused` naming the setting, its value and the relation."""
        f, o, s, t, p = self.frequency, self.output, self.supply, self.tracking, self.protection

        def need(ok, key, value, reason):
            if not ok:
                raise Refused(key, value, reason)

        need(len(f.band_hz) == 2 and f.band_hz[0] < f.band_hz[1], "frequency.band_hz", list(f.band_hz),
             "must be [low, high] with low < high")
        lo, hi = f.band_hz
        need(lo < f.start_hz <= hi, "frequency.start_hz", f.start_hz, f"must be in the band ({lo:g}, {hi:g}] Hz")
        need(lo <= f.default_fixed_hz <= hi, "frequency.default_fixed_hz", f.default_fixed_hz,
             f"must be in the band [{lo:g}, {hi:g}] Hz")
        need(o.voltage_peak <= o.voltage_limit_peak, "output.voltage_peak", o.voltage_peak,
             f"must be <= output.voltage_limit_peak ({o.voltage_limit_peak:g} V)")
        need(o.min_voltage_peak <= o.voltage_peak, "output.min_voltage_peak", o.min_voltage_peak,
             f"must be <= output.voltage_peak ({o.voltage_peak:g} V)")
        need(o.current_limit_a <= o.current_trip_a, "output.current_limit_a", o.current_limit_a,
             f"must be <= output.current_trip_a ({o.current_trip_a:g} A)")
        need(s.undervoltage_trip_fraction <= min(s.undervoltage_warn_fraction, s.undervoltage_release_fraction),
             "supply.undervoltage_trip_fraction", s.undervoltage_trip_fraction,
             "must be <= the warning and release fractions")
        n = len(t.calibration_speed_rad_s)
        for key in ("calibration_sensor_v", "calibration_phase_shift_rad"):
            need(len(getattr(t, key)) == n, f"tracking.{key}", list(getattr(t, key)),
                 f"needs as many entries as tracking.calibration_speed_rad_s ({n})")
        sp = t.calibration_speed_rad_s
        need(all(b > a for a, b in zip(sp, sp[1:], strict=False)), "tracking.calibration_speed_rad_s", list(sp),
             "must increase")
        ph = t.calibration_phase_shift_rad
        need(all(b <= a for a, b in zip(ph, ph[1:], strict=False)), "tracking.calibration_phase_shift_rad", list(ph),
             "must be non-increasing")
        need(p.temperature_warn_c < p.temperature_limit_c, "protection.temperature_warn_c", p.temperature_warn_c,
             f"must be below protection.temperature_limit_c ({p.temperature_limit_c:g} degC)")
        return self


def available_presets():
    return sorted(p.stem for p in CONFIG_DIR.glob("*.yaml"))


def load_config(preset="usr60", rotor="", path=None):
    """Load ``config/<preset>.yaml`` (or ``path``) into a validated :class:`DriverConfig`."""
    path = pathlib.Path(path) if path else CONFIG_DIR / f"{preset}.yaml"
    if not path.is_file():
        raise FileNotFoundError(f"no driver configuration {path} (known presets: {available_presets()})")
    data = yaml.load(path.read_text(), Loader=yaml.CSafeLoader)  # libyaml: ~10x faster than the pure-Python loader
    if data.get("schema") != SCHEMA:
        raise ValueError(f"{path}: schema must be {SCHEMA!r}")
    rotors = {str(k): dict(v or {}) for k, v in (data.get("rotors") or {}).items()}
    base = DriverConfig(
        preset=data["preset"],
        description=str(data.get("description", "")).strip(),
        sensor_electrode=bool(data.get("sensor_electrode", True)),
        rotor=str(data.get("default_rotor", "")),
        rotors=rotors,
    )
    overrides = {}
    for sec in DriverConfig.SECTIONS:
        for key, value in (data.get(sec) or {}).items():
            overrides[f"{sec}.{key}"] = value
    return base.with_overrides(overrides).with_rotor(rotor)
