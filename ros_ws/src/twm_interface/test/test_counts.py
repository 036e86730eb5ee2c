"""Input counts: every message sent is taken, refused, repeated or counted lost; refusals are reported once."""

from hypothesis import given, settings
from hypothesis import strategies as st

from twm_interface import InputCounts, Refused, publisher_id, sequence_number


def test_gaps_in_a_publishers_sequence_are_lost_messages():
    counts = InputCounts(["command"])
    assert counts.sequence("command", b"a", 41) == 40  # the first 40 never reached the node
    assert counts.sequence("command", b"a", 42) == 0
    assert counts.sequence("command", b"b", 1) == 0  # another publisher counts on its own
    assert counts.sequence("command", b"a", 45) == 2
    assert counts.sequence("command", b"a", None) == 0
    assert counts.lost["command"] == 42


def test_refusals_are_counted_and_reported_once():
    counts = InputCounts(["command", "load_torque"])
    counts.take("command")
    text = counts.refuse("load_torque", Refused("load_torque.data", 1e308, "outside [-10, 10] N m"))
    assert text == "load_torque: load_torque.data = 1e+308: outside [-10, 10] N m"
    assert counts.reports() == [text] and counts.reports() == []
    values = counts.values()
    assert values["command_taken"] == 1 and values["load_torque_refused"] == 1 and values["last_refusal"] == text


def test_a_message_offered_again_with_its_stamp_and_fields_is_a_repeat():
    counts = InputCounts(["x"])
    assert not counts.repeat("x", 1, (1.0, float("nan")))
    assert counts.repeat("x", 1, (1.0, float("nan"))) and counts.repeat("x", 1, (1.0, float("nan")))
    assert not counts.repeat("x", 1, (2.0, 0.0)) and not counts.repeat("x", 2, (2.0, 0.0))
    assert not counts.repeat("x", 1, (2.0, 0.0))  # only the last one offered is repeated
    assert counts.repeats == {"x": 2} and "x_repeats" not in counts.values()


def test_message_info_of_rclpy():
    info = {"publication_sequence_number": 7, "publisher_gid": {"implementation_identifier": "x", "data": b"\x01\x02"}}
    assert publisher_id(info) == b"\x01\x02" and sequence_number(info) == 7
    assert sequence_number({"publication_sequence_number": 2**64 - 1}) is None  # RMW_..._UNSUPPORTED
    assert publisher_id(None) is None and sequence_number({}) is None


@settings(max_examples=200, deadline=None, derandomize=True)
@given(st.lists(st.tuples(st.sampled_from([b"a", b"b", b"c"]), st.booleans()), max_size=60))
def test_taken_plus_lost_is_what_was_sent(sends):
    """Publishers send in order; the node takes some of the messages: taken + lost = sent, per publisher."""
    counts = InputCounts(["x"])
    numbers = {}
    taken = 0
    for publisher, delivered in sends:
        numbers[publisher] = numbers.get(publisher, 0) + 1
        if delivered:
            counts.sequence("x", publisher, numbers[publisher])
            taken += 1
    # the messages after each publisher's last delivered one are not known yet: send one more of each
    for publisher, n in numbers.items():
        counts.sequence("x", publisher, n + 1)
        taken += 1
    assert taken + counts.lost["x"] == len(sends) + len(numbers)
