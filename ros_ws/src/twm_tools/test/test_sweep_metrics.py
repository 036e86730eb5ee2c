"""Sweep metrics against responses whose values are known in closed form, and the collector on ticks."""

import math
from types import SimpleNamespace

import numpy as np
import pytest

from twm_tools.sweep.metrics import COLUMNS, KELVIN, Collector, Settings, step_response

T = np.arange(0.0, 8.0 + 1e-9, 0.01)  # [s], the engine's 100 Hz ticks


def test_first_order_response_settles_at_tau_ln_fifty_without_overshoot():
    tau = 0.5
    y = 10.0 * (1.0 - np.exp(-T / tau))
    m = step_response(T, y, np.full_like(T, 12.0), Settings((0.0, 8.0), band=0.02, steady=1.0))
    assert m["final_speed_rad_s"] == pytest.approx(10.0, abs=1e-5)
    assert m["speed_error_rad_s"] == pytest.approx(-2.0, abs=1e-5)  # slower than commanded
    assert m["overshoot_pct"] == pytest.approx(0.0, abs=1e-3)  # (yf, a mean, is a hair below the last values)
    assert m["settling_time_s"] == pytest.approx(tau * math.log(50.0), abs=0.011)  # |y - yf| <= 2 %


def test_underdamped_response_overshoots_as_the_second_order_formula_says():
    zeta, wn = 0.3, 8.0
    wd = wn * math.sqrt(1 - zeta**2)
    y = -5.0 * (1 - np.exp(-zeta * wn * T) * (np.cos(wd * T) + zeta / math.sqrt(1 - zeta**2) * np.sin(wd * T)))
    m = step_response(T, y, np.full_like(T, -5.0), Settings((0.0, 8.0), band=0.02, steady=1.0))
    assert m["overshoot_pct"] == pytest.approx(100 * math.exp(-math.pi * zeta / math.sqrt(1 - zeta**2)), rel=0.01)
    envelope = math.log(1 / (0.02 * math.sqrt(1 - zeta**2))) / (zeta * wn)  # |y - yf| < 2 % from here on
    assert envelope - math.pi / wd <= m["settling_time_s"] <= envelope + 0.01  # within the last half period
    assert m["speed_error_rad_s"] == pytest.approx(0.0, abs=1e-6)  # in the commanded (negative) direction


def test_a_window_measures_only_its_part_and_a_response_still_moving_has_not_settled():
    y = np.where(T < 4.0, 3.0, 3.0 - 2.0 * (1 - np.exp(-(T - 4.0) / 0.2)))  # a load step at 4 s
    m = step_response(T, y, np.full_like(T, 3.0), Settings((4.0, 8.0), band=0.02, steady=0.5))
    assert m["final_speed_rad_s"] == pytest.approx(1.0, abs=1e-6)
    assert m["settling_time_s"] == pytest.approx(0.2 * math.log(50.0), abs=0.011)
    ramp = step_response(T, T, np.zeros_like(T), Settings((0.0, 8.0), band=0.02, steady=1.0))
    assert math.isnan(ramp["settling_time_s"]) and math.isnan(ramp["overshoot_pct"])  # still moving: no final value
    flat = step_response(T, np.ones_like(T), np.ones_like(T), Settings((0.0, 8.0), band=0.02, steady=1.0))
    assert math.isnan(flat["overshoot_pct"]) and math.isnan(flat["settling_time_s"])


def tick(t, speed=0.0, power=(0.0, 0.0), temps=(300.0, 301.0), state="tracking", faults=(), command=None):
    messages = []
    if command is not None:
        messages.append(("/twm/driver_command", {"enable": command != 0, "direction": -1 if command < 0 else 1,
                                                 "speed_setpoint": abs(command)}))
    messages.append(("/twm/driver_status", {"state_name": state, "active_faults": list(faults)}))
    snapshot = SimpleNamespace(speed=speed, input_power=power[0], output_power=power[1], stator_temperature=temps[0],
                               rotor_temperature=temps[1])
    return SimpleNamespace(t=t, snapshot=snapshot, messages=messages)


def test_collector_integrates_energy_counts_fault_onsets_and_times_each_state():
    c = Collector(Settings((0.0, 1.0), band=0.02, steady=0.2))
    for k in range(101):
        t = k * 0.01
        faults = ("supply_sag",) if 20 <= k < 30 or 50 <= k < 60 else ()
        faults += ("stall",) if k >= 90 else ()
        c(tick(t, speed=-2.0 * t, power=(10.0, 4.0), temps=(300.0 + 10 * t, 305.0 - t),
               state="sweeping" if k < 40 else "fault" if k >= 90 else "tracking", faults=faults,
               command=-2.0 if k == 0 else None))
    m = c.metrics()
    assert set(m) == set(COLUMNS)
    assert m["energy_in_j"] == pytest.approx(10.0) and m["energy_out_j"] == pytest.approx(4.0)
    assert m["faults"] == "supply_sag;stall" and m["fault_count"] == 3
    assert m["time_sweeping_s"] == pytest.approx(0.4) and m["time_tracking_s"] == pytest.approx(0.5)
    assert m["time_fault_s"] == pytest.approx(0.1) and m["time_disabled_s"] == 0.0
    assert m["stator_temp_peak_c"] == pytest.approx(310.0 - KELVIN) and m["rotor_temp_peak_c"] == pytest.approx(
        305.0 - KELVIN)
    assert m["rotor_temp_final_c"] == pytest.approx(304.0 - KELVIN)
    # final value: the mean of -2 t over [0.8, 1] s = -1.8 rad/s; 0.2 rad/s slower than commanded
    assert m["setpoint_rad_s"] == -2.0 and m["speed_error_rad_s"] == pytest.approx(-0.2)
