"""The CDR encoder against rclpy's serialisation, for every message type twm records, on random values.

rclpy leaves padding bytes uninitialised, and its buffer has the length of rmw's size estimate, which counts
the alignment of empty sequences that Fast CDR does not write (unused bytes after the last field). So the
bytes are compared where rclpy's are not padding: the encoder's are a prefix of rclpy's except where they
are zero (padding, never garbage), and rclpy decodes them back to the very message.
"""

import math

import pytest
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from hypothesis import given, settings
from hypothesis import strategies as st
from rclpy.serialization import deserialize_message, serialize_message
from sensor_msgs.msg import JointState, Temperature
from std_msgs.msg import Float64, String

from twm_interface import cdr, ros_types
from twm_msgs.msg import DriveCommand, DriverCommand, DriverStatus, ElectricalFeedback, MotorState

finite = st.floats(allow_nan=False, allow_infinity=False, width=64)
anything = st.floats(width=64)  # NaN and inf too: a bag must carry what was published
text = st.text(alphabet=st.characters(codec="utf-8", exclude_characters="\x00"), max_size=12)
small = st.lists(anything, max_size=5)


def stamp():
    return st.tuples(st.integers(-(2**31), 2**31 - 1), st.integers(0, 999_999_999), text)


def _header(msg, h):
    msg.header.stamp.sec, msg.header.stamp.nanosec, msg.header.frame_id = h
    return msg


@st.composite
def messages(draw):
    kind = draw(st.sampled_from(["motor_state", "driver_status", "driver_command", "drive_command", "feedback",
                                 "joint", "temperature", "diagnostics", "string", "float"]))
    h = draw(stamp())
    if kind == "motor_state":
        m = _header(MotorState(), h)
        for name, typ in m.get_fields_and_field_types().items():
            if typ == "double":
                setattr(m, name, draw(anything))
        m.stator_modal, m.rotor_modal = draw(st.lists(anything, min_size=4, max_size=4)), [0.0, 1.0, 2.0, 3.0]
        m.solver_status = draw(st.integers(0, 255))
    elif kind == "driver_status":
        m = _header(DriverStatus(), h)
        m.state, m.tracking_mode, m.speed_mode = draw(st.tuples(*[st.integers(0, 255)] * 3))
        m.state_name, m.frequency, m.speed_measured = draw(text), draw(anything), draw(anything)
        m.fault_flags, m.active_faults = draw(st.integers(0, 2**32 - 1)), draw(st.lists(text, max_size=4))
    elif kind == "driver_command":
        m = _header(DriverCommand(), h)
        m.enable, m.direction, m.speed_setpoint = draw(st.booleans()), draw(st.integers(-128, 127)), draw(anything)
        m.tracking_mode, m.speed_mode, m.fixed_frequency = draw(st.integers(0, 255)), 1, draw(anything)
    elif kind == "drive_command":
        m = _header(DriveCommand(), h)
        m.enable, m.amplitude_a, m.frequency, m.phase_b = draw(st.booleans()), draw(anything), 4e4, draw(anything)
        m.harmonic_orders = draw(st.lists(st.integers(0, 255), max_size=4))
        m.harmonic_amplitude_a, m.harmonic_phase_b = draw(small), draw(small)
    elif kind == "feedback":
        m = _header(ElectricalFeedback(), h)
        m.sensor_available, m.sensor_amplitude, m.input_power = draw(st.booleans()), draw(anything), draw(finite)
    elif kind == "joint":
        m = _header(JointState(), h)
        m.name, m.position, m.velocity, m.effort = draw(st.lists(text, max_size=3)), draw(small), draw(small), []
    elif kind == "temperature":
        m = _header(Temperature(), h)
        m.temperature, m.variance = draw(anything), draw(finite)
    elif kind == "diagnostics":
        m = _header(DiagnosticArray(), h)
        m.status = [DiagnosticStatus(level=bytes([draw(st.integers(0, 3))]), name=draw(text), message=draw(text),
                                     hardware_id=draw(text),
                                     values=[KeyValue(key=draw(text), value=draw(text)) for _ in range(draw(st.integers(0, 3)))])
                    for _ in range(draw(st.integers(0, 2)))]
    elif kind == "string":
        m = String(data=draw(text))
    else:
        m = Float64(data=draw(anything))
    return m


def _same(a, b):
    """Message equality that treats NaN as equal to NaN."""
    for name in a.get_fields_and_field_types():
        x, y = getattr(a, name), getattr(b, name)
        if hasattr(x, "get_fields_and_field_types"):
            if not _same(x, y):
                return False
        elif isinstance(x, float):
            if not (x == y or (math.isnan(x) and math.isnan(y))):
                return False
        elif isinstance(x, list | tuple) and x and hasattr(x[0], "get_fields_and_field_types"):
            if len(x) != len(y) or not all(_same(p, q) for p, q in zip(x, y, strict=True)):
                return False
        else:
            xs, ys = list(x) if not isinstance(x, str | bytes | int | bool) else [x], None
            ys = list(y) if not isinstance(y, str | bytes | int | bool) else [y]
            if len(xs) != len(ys) or not all(p == q or (p != p and q != q) for p, q in zip(xs, ys, strict=True)):
                return False
    return True


@settings(max_examples=400, deadline=None)
@given(messages())
def test_cdr_bytes_decode_to_the_message_and_match_rclpy_but_for_zeroed_padding(msg):
    mine = cdr.serialize(ros_types.type_name_of(msg), cdr.values_of(msg))
    ref = serialize_message(msg)
    assert len(mine) <= len(ref)
    assert _same(deserialize_message(mine, type(msg)), msg)
    assert all(a == 0 for a, b in zip(mine, ref[: len(mine)], strict=True) if a != b)  # only where mine is padding


def test_cdr_reports_the_type_and_field_it_cannot_serialise():
    with pytest.raises(cdr.CdrError, match="twm_msgs/msg/MotorState"):
        cdr.serialize("twm_msgs/msg/MotorState", {"speed": 1.0})
