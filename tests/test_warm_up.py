"""The thermal narrative of the thesis's Figure 3.41 over long runs.

The USR60 (0.115 in rotor) under the Shinsei-style driver (amplitude hold, constant speed input), 22 °C
ambient, cooling air at ambient: the model's physics and the driver's logic in one process
(tests/warm_up.py), so that an hour of motor time is affordable. The real-node five-minute runs are in
test_driver_with_model.py. The curves are printed (pytest -s) for the README.
"""

import numpy as np
import pytest
from warm_up import warm_up

pytestmark = pytest.mark.timeout(1800)


def _at(samples, t):
    return min(samples, key=lambda s: abs(s.t - t))


def _slope(samples, t0, t1):
    """Stator temperature rise rate [K/min] between t0 and t1 [s]."""
    return (_at(samples, t1).stator - _at(samples, t0).stator) / (t1 - t0) * 60.0


def _print(label, samples, times):
    print(f"\n{label}: t [min], stator [degC], housing [degC], drive f [Hz], resonance [Hz], speed [rad/s], "
          "input power [W]")
    for t in times:
        s = _at(samples, t)
        print(f"  {t / 60:5.1f} {s.stator:7.2f} {s.housing:7.2f} {s.frequency:9.1f} {s.resonance:9.1f} "
              f"{s.speed:7.2f} {s.input_power:6.2f}")


@pytest.fixture(scope="module")
def uncooled():
    return warm_up(3600.0)


@pytest.fixture(scope="module")
def forced_air():
    return warm_up(600.0, cooling="forced_air")


@pytest.fixture(scope="module")
def valve_opened():
    return warm_up(900.0, valve_at=300.0)


def test_uncooled_rise_is_nearly_linear_over_five_minutes_and_reaches_50_to_65_C(uncooled):
    _print("uncooled", uncooled, [0, 60, 120, 180, 240, 300, 600, 900, 1200, 1800, 2400, 3000, 3600])
    early, late = _slope(uncooled, 60, 120), _slope(uncooled, 240, 300)
    assert _at(uncooled, 300).stator - _at(uncooled, 0).stator > 5.0
    # "a nearly linear temperature rise ... no sign of stabilizing" at the five-minute mark: the fifth
    # minute's rise is still more than half the second's (the first half-minute heats the stator alone)
    assert late > 0.5 * early
    assert 50.0 <= _at(uncooled, 3600).stator <= 65.0  # "50-65 C after extended running"
    # the resonance falls with the heat and the driver follows it down
    assert _at(uncooled, 3600).resonance < _at(uncooled, 10).resonance - 100.0
    assert _at(uncooled, 3600).frequency < _at(uncooled, 10).frequency - 100.0
    assert all(np.isfinite([s.stator, s.speed, s.sensor]).all() for s in uncooled)


def test_forced_air_levels_near_30_C_within_five_minutes(forced_air):
    _print("forced air", forced_air, [0, 60, 120, 180, 240, 300, 420, 600])
    assert 27.0 <= _at(forced_air, 300).stator <= 33.0
    assert abs(_at(forced_air, 600).stator - _at(forced_air, 300).stator) < 1.5  # levelled
    assert abs(_slope(forced_air, 240, 300)) < 0.25 * _slope(forced_air, 0, 60)


def test_opening_the_valve_at_five_minutes_brings_the_uncooled_motor_toward_the_cooled_one(valve_opened, forced_air):
    """"when the valve was opened after five minutes during the uncooled test, each metric tended toward the
    cooled case within approximately the same time constant"."""
    _print("valve opened at 5 min", valve_opened, [240, 300, 360, 420, 480, 600, 900])
    hot, cooled = _at(valve_opened, 300), _at(forced_air, 600)
    after = _at(valve_opened, 600)
    assert hot.stator - cooled.stator > 4.0
    assert abs(after.stator - cooled.stator) < 0.25 * (hot.stator - cooled.stator)
    assert after.frequency > hot.frequency and after.speed > hot.speed  # frequency and speed follow the trend
