"""The one checker: what a field accepts, what it refuses and how a refusal reads."""

import math

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from twm_interface import Field, Interface, Refused, did_you_mean

VOLTS = Field("amplitude_a", "float", "V", 0.0, 400.0, text="phase A amplitude")
RATE = Field("efficiency", "float", "", 0.0, 1.0, low_open=True)
DIRECTION = Field("direction", "int", choices=(-1, 0, 1))
COOLING = Field("cooling", "str", choices=("natural", "forced_air"))
FREQUENCY = Field("fixed_frequency", "float", "Hz", 38500.0, 45000.0, also=(0.0,))
SENSOR = Field("sensor_amplitude", "float", "V", 0.0, 1e4, nan="not available")
LIST = Field("calibration_sensor_v", "floats", "V", 0.0, 1e3, min_items=2)
IFACE = Interface("DriveCommand", [VOLTS, DIRECTION, COOLING])


def test_a_refusal_names_field_value_and_range():
    with pytest.raises(Refused) as err:
        IFACE.check("amplitude_a", 1e308)
    assert str(err.value) == "DriveCommand.amplitude_a = 1e+308: outside [0, 400] V"
    assert err.value.field == "DriveCommand.amplitude_a" and err.value.value == 1e308
    with pytest.raises(Refused, match=r"efficiency = 0: outside \(0, 1\]"):
        RATE.check(0.0)
    with pytest.raises(Refused, match=r"must be finite"):
        VOLTS.check(math.nan)
    with pytest.raises(Refused, match=r"one of -1, 0, 1"):
        DIRECTION.check(5)
    with pytest.raises(Refused, match=r"must be true or false"):
        Field("enable", "bool").check(1)


def test_types_are_not_coerced_beyond_exact_numbers():
    assert VOLTS.check(3) == 3.0 and isinstance(VOLTS.check(3), float)
    assert DIRECTION.check(-1.0) == -1 and isinstance(DIRECTION.check(-1.0), int)
    for bad in ("3", True, None, [1.0]):
        with pytest.raises(Refused, match="must be a number"):
            VOLTS.check(bad)
    with pytest.raises(Refused, match="integer"):
        Field("counts", "int", low=1).check(2.5)


def test_unknown_names_get_the_nearest_known_one():
    with pytest.raises(Refused, match=r"DriveCommand.amplitud_a: unknown \(did you mean 'amplitude_a'\?\)"):
        IFACE.check("amplitud_a", 1.0)
    with pytest.raises(Refused, match=r"unknown; known: amplitude_a, direction, cooling"):
        IFACE.check("zzz", 1.0)
    with pytest.raises(Refused, match=r"one of natural, forced_air \(did you mean 'forced_air'\?\)"):
        IFACE.check("cooling", "forced-air")
    assert did_you_mean("ambiant_temperature", ["ambient_temperature", "cooling"]) == \
        " (did you mean 'ambient_temperature'?)"


def test_extra_values_nan_meanings_and_lists():
    assert FREQUENCY.check(0.0) == 0.0 and FREQUENCY.check(40e3) == 40e3
    with pytest.raises(Refused, match=r"0 or \[38500, 45000\] Hz"):
        FREQUENCY.check(10.0)
    assert math.isnan(SENSOR.check(math.nan))
    with pytest.raises(Refused):
        SENSOR.check(math.inf)
    assert LIST.check([0, 35.0]) == (0.0, 35.0)
    with pytest.raises(Refused, match=r"calibration_sensor_v\[1\] = nan"):
        LIST.check([0.0, math.nan])
    with pytest.raises(Refused, match=">= 2 numbers"):
        LIST.check([1.0])
    assert FREQUENCY.within(29e3, 34e3).allowed() == "0 or [29000, 34000] Hz"


@settings(max_examples=300, deadline=None, derandomize=True)
@given(st.one_of(st.floats(allow_nan=True, allow_infinity=True), st.integers(), st.booleans(), st.text(max_size=5),
                 st.none(), st.lists(st.floats(), max_size=3)))
def test_every_value_is_taken_within_its_range_or_refused_by_name(value):
    for field in (VOLTS, RATE, DIRECTION, FREQUENCY, SENSOR, LIST, COOLING):
        try:
            out = field.check(value)
        except Refused as exc:
            assert str(exc).startswith(field.name)
            continue
        if field.kind == "float" and not (field.nan and math.isnan(out)):
            assert math.isfinite(out) and (out in field.also or field.low <= out <= field.high)
        if field.kind == "int":
            assert out in field.choices
