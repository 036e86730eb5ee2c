"""Test helper (not tests): the values a fuzz draws, and which output fields may be NaN.

:func:`nasty` draws from everything a careless user or a fault injector sends: NaN, +-inf, +-1e308, huge
integers, wrong types, negative and out-of-range numbers, and valid ones. :func:`nan_able` reads from a
twm_msgs message file which fields it documents as NaN-able ("NaN when ..."); :func:`non_finite` lists the
other fields of a message (as a mapping, or an rclpy message) that are NaN or infinite.
"""

import math

from hypothesis import strategies as st

from twm_interface import ros_types

SPECIAL = (math.nan, math.inf, -math.inf, 1e308, -1e308, 1e200, -1.0, -5.0, 0.0, 2**31 - 1, 2**63, -(2**63), 10**30)
WRONG_TYPES = ("fast", "", None, [], [1.0], {}, b"\x00", True)


def nasty(valid=None):
    """A value: special numbers, wrong types, any float or integer, or one of ``valid`` (a strategy)."""
    parts = [st.sampled_from(SPECIAL), st.sampled_from(WRONG_TYPES), st.floats(), st.integers(-(2**70), 2**70)]
    return st.one_of(*([valid] * 3 if valid is not None else []), *parts)


def wire_float(valid):
    """A float64 field's value on the wire: special, any float, or ``valid`` (a strategy)."""
    return st.one_of(valid, valid, st.sampled_from([v for v in SPECIAL if abs(v) < 2**63]).map(float), st.floats())


def nan_able(type_name):
    """The fields of ``twm_msgs/msg/<T>`` whose declaration (its comment, inline or on the lines before)
    says NaN."""
    pkg, _, base = ros_types.normalize(type_name).split("/")
    out, comment = set(), ""
    for line in (ros_types._share(pkg) / "msg" / f"{base}.msg").read_text().splitlines():
        code, _, note = line.partition("#")
        if not code.strip():
            comment += note
            continue
        words = code.split()
        if len(words) >= 2 and "=" not in code and "NaN" in comment + note:
            out.add(words[1])
        comment = ""
    return out


def _flat(values, prefix=""):
    if hasattr(values, "get_fields_and_field_types"):
        values = {name: getattr(values, name) for name in values.get_fields_and_field_types()}
    if isinstance(values, dict):
        for k, v in values.items():
            yield from _flat(v, f"{prefix}{k}.")
    elif isinstance(values, str | bytes):
        return
    elif hasattr(values, "__len__") and not isinstance(values, dict):
        for i, v in enumerate(values):
            yield from _flat(v, f"{prefix}{i}.")
    else:
        yield prefix[:-1], values


def non_finite(values, allowed=()):
    """``[(field, value)]`` of the NaN or infinite floats of a message, but the top-level fields ``allowed``."""
    return [(k, v) for k, v in _flat(values) if isinstance(v, float) and not math.isfinite(v)
            and k.split(".")[0] not in allowed]
