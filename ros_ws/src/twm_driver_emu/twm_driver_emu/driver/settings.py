"""The driver's settings declared: every ``section.key`` of a settings file, with its unit and allowed range.

:data:`SETTINGS` is the one declaration the loader, the node's parameter checks and the package README's
settings table use (:meth:`~twm_driver_emu.driver.config.DriverConfig.with_overrides` checks every value
here, then :meth:`~twm_driver_emu.driver.config.DriverConfig.validate` the relations between them). The
defaults are the fields of :mod:`.config`; the values of each motor are in its settings file. Ranges are
those of drive electronics for a motor of the USR60's size, wide enough for every preset and narrow enough
that no value can make the logic divide by zero, overflow or run a loop backwards.
"""

import math

from twm_interface import Field, Interface

#: Largest drive amplitude the model accepts [V peak] (twm_model's DriveCommand declaration).
MAX_OUTPUT_V = 400.0


def _f(name, unit, low, high, text, low_open=False, kind="float", min_items=0):
    return Field(name, kind, unit, low, high, low_open=low_open, min_items=min_items, text=text)


SETTINGS = Interface("", [
    # frequency
    _f("frequency.band_hz", "Hz", 1e3, 1e6, "[low, high] allowed drive band (the motor preset's)", kind="floats",
       min_items=2),
    _f("frequency.start_hz", "Hz", 1e3, 1e6, "start-up and pull-out-recovery frequency, above resonance, in the band"),
    _f("frequency.sweep_rate_hz_per_s", "Hz/s", 0.0, 1e6, "start-up sweep rate", low_open=True),
    _f("frequency.slew_hz_per_s", "Hz/s", 0.0, 1e7, "rate limit of the frequency in tracking", low_open=True),
    _f("frequency.temp_coeff_per_k", "1/K", -0.01, 0.01, "relative frequency change per kelvin (floor, estimate)"),
    _f("frequency.reference_temperature_c", "degC", -40.0, 150.0, "temperature the frequencies and calibrations "
       "refer to"),
    _f("frequency.nominal_resonance_hz", "Hz", 1e3, 1e6, "pull-out (jump-down) frequency at the reference "
       "temperature, working voltage, no load"),
    _f("frequency.floor_margin_hz", "Hz", 0.0, 1e4, "floor above the resonance estimate"),
    _f("frequency.default_fixed_hz", "Hz", 1e3, 1e6, "fixed frequency when a command gives 0, in the band"),
    # output
    _f("output.rated_voltage_rms", "V", 0.0, MAX_OUTPUT_V, "nameplate drive voltage, rms (informative)", low_open=True),
    _f("output.voltage_peak", "V", 0.0, MAX_OUTPUT_V, "working output amplitude (peak), <= voltage_limit_peak",
       low_open=True),
    _f("output.voltage_limit_peak", "V", 0.0, MAX_OUTPUT_V, "largest amplitude the stage delivers (peak)",
       low_open=True),
    _f("output.min_voltage_peak", "V", 0.0, MAX_OUTPUT_V, "lowest drive amplitude of the speed-via-amplitude "
       "loop, <= voltage_peak"),
    _f("output.amplitude_slew_v_per_s", "V/s", 0.0, 1e6, "amplitude slew rate", low_open=True),
    _f("output.phase_slew_rad_per_s", "rad/s", 0.0, 1e4, "phase slew rate", low_open=True),
    _f("output.min_phase_rad", "rad", 0.0, math.pi / 2, "smallest |phase_b| of the speed-via-phase loop"),
    _f("output.current_limit_a", "A", 0.0, 100.0, "peak phase current where the output folds back",
       low_open=True),
    _f("output.current_trip_a", "A", 0.0, 100.0, "peak phase current that trips the amplifier, >= current_limit_a",
       low_open=True),
    _f("output.output_resistance_ohm", "ohm", 0.0, 100.0, "output stage + transformer winding resistance"),
    # supply
    _f("supply.voltage_v", "V", 0.0, 1000.0, "nominal DC supply", low_open=True),
    _f("supply.internal_resistance_ohm", "ohm", 0.0, 100.0, "supply + wiring resistance"),
    _f("supply.current_limit_a", "A", 0.0, 1000.0, "supply current limit", low_open=True),
    _f("supply.efficiency", "", 0.0, 1.0, "amplifier efficiency", low_open=True),
    _f("supply.quiescent_power_w", "W", 0.0, 1000.0, "logic, oscillator, gate drive"),
    _f("supply.boost_gain", "", 0.0, 100.0, "peak output volts per bus volt at full modulation", low_open=True),
    _f("supply.undervoltage_warn_fraction", "", 0.0, 1.0, "of voltage_v: supply_sag warning below"),
    _f("supply.undervoltage_trip_fraction", "", 0.0, 1.0, "of voltage_v: lockout below, <= the warning fraction"),
    _f("supply.undervoltage_release_fraction", "", 0.0, 1.0, "of voltage_v: lockout releases above, >= the trip "
       "fraction"),
    # tracking
    _f("tracking.calibration_speed_rad_s", "rad/s", 0.0, 1000.0, "no-load speeds of the factory calibration "
       "(increasing)", kind="floats", min_items=2),
    _f("tracking.calibration_sensor_v", "V", 0.0, 1e4, "sensor amplitude (peak) at those speeds: the amplitude-hold "
       "targets", kind="floats", min_items=2),
    _f("tracking.calibration_phase_shift_rad", "rad", -math.pi, 0.0, "sensor phase shift from its start-frequency "
       "value at those speeds (non-increasing): the phase-lock targets", kind="floats", min_items=2),
    _f("tracking.rated_speed_rad_s", "rad/s", 0.0, 1000.0, "no-load speed at the rated frequency: the target "
       "when a speed loop acts on phase (or, under phase lock, on amplitude)", low_open=True),
    _f("tracking.stop_below_rad_s", "rad/s", 0.0, 100.0, "setpoints below this idle the output"),
    _f("tracking.amplitude_gain_hz_per_s", "Hz/s", 0.0, 1e7, "amplitude-hold integral gain per unit relative error"),
    _f("tracking.sweep_done_fraction", "", 0.0, 2.0, "the sweep ends at this x the amplitude target",
       low_open=True),
    _f("tracking.sensor_filter_s", "s", 0.0, 10.0, "sensor low-pass time constant"),
    _f("tracking.noisy_filter_s", "s", 0.0, 10.0, "sensor low-pass time constant while the sensor is noisy"),
    _f("tracking.noisy_gain_factor", "", 0.0, 1.0, "loop gain factor while the sensor is noisy"),
    _f("tracking.phase_gain_hz_per_s_per_rad", "Hz/(s rad)", 0.0, 1e7, "phase-lock integral gain"),
    # speed_loop
    Field("speed_loop.encoder_counts_per_rev", "int", "", 1, 2**31 - 1, text="encoder counts per revolution"),
    _f("speed_loop.speed_filter_s", "s", 0.0, 10.0, "speed low-pass time constant"),
    _f("speed_loop.kp_frequency_hz", "Hz s/rad", 0.0, 1e6, "speed via frequency: proportional gain"),
    _f("speed_loop.ki_frequency_hz", "Hz/rad", 0.0, 1e7, "speed via frequency: integral gain"),
    _f("speed_loop.kp_phase_rad", "s", 0.0, 100.0, "speed via phase: proportional gain [rad per rad/s]"),
    _f("speed_loop.ki_phase_rad", "", 0.0, 1e4, "speed via phase: integral gain [rad per rad/s per s]"),
    _f("speed_loop.kp_amplitude_v", "V s/rad", 0.0, 1e4, "speed via amplitude: proportional gain (sensor V under "
       "amplitude hold, drive V otherwise)"),
    _f("speed_loop.ki_amplitude_v", "V/rad", 0.0, 1e5, "speed via amplitude: integral gain"),
    # protection
    _f("protection.pullout_gain_fraction", "", 0.0, 1.0, "pull-out: sensor/drive gain below this x its recent peak"),
    _f("protection.pullout_window_s", "s", 0.0, 3600.0, "window of that peak", low_open=True),
    _f("protection.pullout_hysteresis_hz", "Hz", 0.0, 1e5, "the peak counts only at frequencies above f - this"),
    Field("protection.max_pullouts", "int", "", 0, 10**6, text="more pull-outs than this within pullout_period_s: "
          "pullout fault"),
    _f("protection.pullout_period_s", "s", 0.0, 86400.0, "period of that count", low_open=True),
    _f("protection.temperature_warn_c", "degC", -40.0, 300.0, "derating starts, < temperature_limit_c"),
    _f("protection.temperature_limit_c", "degC", -40.0, 300.0, "over-temperature shutdown"),
    _f("protection.temperature_hysteresis_k", "K", 0.0, 100.0, "restart below the limit minus this"),
    _f("protection.derate_min_fraction", "", 0.0, 1.0, "derate factor just below the limit"),
    _f("protection.stall_speed_rad_s", "rad/s", 0.0, 1000.0, "encoder stall: speed below this"),
    _f("protection.stall_time_s", "s", 0.0, 3600.0, "... for this long", low_open=True),
    _f("protection.stall_amplitude_fraction", "", 0.0, 1.0, "stall without encoder: at the floor with the sensor "
       "amplitude below this x target"),
    _f("protection.sensor_open_ratio", "", 0.0, 1.0, "sensor V per drive V below this: sensor_disconnected"),
    _f("protection.sensor_open_time_s", "s", 0.0, 3600.0, "... for this long", low_open=True),
    _f("protection.sensor_open_noise_v", "V", 0.0, 100.0, "pick-up an open sensor input reads (rms)"),
    _f("protection.noise_warn_fraction", "", 0.0, 10.0, "sensor noise std above this x amplitude: sensor_noisy"),
    _f("protection.vibration_limit_ratio", "", 1.0, 100.0, "sensor amplitude above this x the largest calibrated "
       "one: stall", low_open=True),
    _f("protection.vibration_limit_time_s", "s", 0.0, 3600.0, "... for this long", low_open=True),
    _f("protection.instability_current_fraction", "", 0.0, 1.0, "phase-current scatter above this x its amplitude: "
       "squeal (contact instability)", low_open=True),
    _f("protection.instability_time_s", "s", 0.0, 3600.0, "... for this long", low_open=True),
    _f("protection.instability_margin_hz", "Hz", 0.0, 1e4, "the floor is raised this far above where it squealed"),
    _f("protection.phase_loss_ratio", "", 0.0, 1.0, "one phase's current/voltage below this x the other's: "
       "phase_lost"),
    _f("protection.phase_loss_time_s", "s", 0.0, 3600.0, "... for this long", low_open=True),
    _f("protection.min_check_voltage_fraction", "", 0.0, 1.0, "sensor, phase and pull-out checks need the drive "
       "above this x voltage_peak"),
    _f("protection.reversal_speed_rad_s", "rad/s", 0.0, 1000.0, "reversal waits at zero output for |speed| below "
       "this"),
    _f("protection.reversal_max_wait_s", "s", 0.0, 3600.0, "... at most this long"),
], "the driver's settings (settings file keys, node parameters section.key)")
