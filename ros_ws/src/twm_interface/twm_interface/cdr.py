"""CDR serialisation of ROS 2 messages from plain values: fast, deterministic, no rclpy.

The bytes are what rmw_fastrtps puts on the wire and rosbag2 stores (XCDR1, little endian: a 4-byte
encapsulation header, each primitive aligned to its size counted from the end of that header, strings and
sequences prefixed by a uint32 length), with one difference that matters for bags: padding is always zero.
rclpy's ``serialize_message`` leaves padding bytes uninitialised, so two identical messages can differ in
their bytes; a bag written from here is byte-identical run to run.

Encoders are generated per type from the installed type descriptions (``share/<pkg>/msg/<T>.json``), one
Python function per type in which runs of fixed-size fields are packed by one ``struct`` call, so a
``twm_msgs/MotorState`` costs a few microseconds (``serialize_message`` of an rclpy message: ~40 µs plus ~25 µs
to fill it). Values are given as a mapping of field name to value, nested messages as mappings, arrays and
sequences as sequences, ``byte`` fields as ``bytes`` of length 1. :func:`values_of` turns an rclpy message
into that form.
"""

from __future__ import annotations

import functools
import struct

from twm_interface import ros_types

#: type_description_interfaces/FieldType ids of the primitives: (struct code, size)
PRIMITIVES = {
    2: ("b", 1), 3: ("B", 1), 4: ("h", 2), 5: ("H", 2), 6: ("i", 4), 7: ("I", 4), 8: ("q", 8), 9: ("Q", 8),
    10: ("f", 4), 11: ("d", 8), 13: ("B", 1), 15: ("?", 1), 16: ("c", 1),
}
NESTED, STRING = 1, 17
ARRAY, BOUNDED_SEQUENCE, SEQUENCE = 48, 96, 144
ENCAPSULATION = b"\x00\x01\x00\x00"  # CDR_LE


class CdrError(TypeError):
    """A message type or value the encoder cannot serialise; the message names the type and field."""


def _fields(type_name):
    """(name, base type id, container, capacity, nested type) of each field of ``type_name``."""
    desc = ros_types._type_description(type_name)["type_description_msg"]
    types = {d["type_name"]: d for d in [desc["type_description"], *desc["referenced_type_descriptions"]]}
    out = []
    for f in types[type_name]["fields"]:
        tid = f["type"]["type_id"]
        container = max((c for c in (ARRAY, BOUNDED_SEQUENCE, SEQUENCE) if tid >= c and tid - c < 48), default=0)
        out.append((f["name"], tid - container, container, f["type"]["capacity"], f["type"]["nested_type_name"]))
    return out


def _run_structs(codes):
    """``struct.Struct`` of a run of fixed-size fields for each start offset modulo 8 (padding inserted)."""
    structs = []
    for start in range(8):
        fmt, pos = "<", start
        for code, size, count in codes:
            pad = -pos % size
            fmt += "x" * pad + (f"{count}{code}" if count > 1 else code)
            pos += pad + size * count
        structs.append(struct.Struct(fmt))
    return structs


class _Generator:
    """Python source of the encoder functions of a type and its nested types."""

    def __init__(self):
        self.env = {"_pad": _pad, "_string": _string, "_pack": struct.pack, "CdrError": CdrError}
        self.done = set()
        self.lines = []

    def function(self, type_name):
        name = "enc_" + type_name.replace("/", "_")
        if type_name in self.done:
            return name
        self.done.add(type_name)
        body, run = [], []

        def flush():
            if run:
                key = f"run{len(self.env)}"
                self.env[key] = _run_structs([(c, s, n) for _, c, s, n in run])
                args = ", ".join(f"*v[{f!r}]" if n > 1 else f"v[{f!r}]" for f, _, _, n in run)
                body.append(f"    b += {key}[(len(b) - 4) % 8].pack({args})")
                run.clear()

        for field, base, container, capacity, nested in _fields(type_name):
            if base in PRIMITIVES and container in (0, ARRAY):
                code, size = PRIMITIVES[base]
                run.append((field, code, size, capacity if container == ARRAY else 1))
                continue
            flush()
            item = "x" if container else f"v[{field!r}]"
            if container in (BOUNDED_SEQUENCE, SEQUENCE):
                body.append(f"    seq = v[{field!r}]")
                body.append("    _pad(b, 4); b += _pack('<I', len(seq))")
            if base in PRIMITIVES and container:
                code, size = PRIMITIVES[base]
                # elements are aligned to their size, but an empty sequence adds no padding (as Fast CDR)
                body.append(f"    if seq:\n        _pad(b, {size}); b += _pack('<%d{code}' % len(seq), *seq)")
                continue
            if base == STRING:
                encode = f"_string(b, {item})"
            elif base == NESTED:
                encode = f"{self.function(nested)}({item}, b)"
            else:
                raise CdrError(f"{type_name}.{field}: field type id {base} is not supported")
            if container == ARRAY:
                body.append(f"    for x in v[{field!r}]:\n        {encode}")
            elif container:
                body.append(f"    for x in seq:\n        {encode}")
            else:
                body.append(f"    {encode}")
        flush()
        self.lines += [f"def {name}(v, b):", *(body or ["    pass"]), ""]
        return name


def _pad(b, size):
    b += b"\x00" * (-(len(b) - 4) % size)


def _string(b, text):
    data = text.encode()
    b += b"\x00" * (-(len(b) - 4) % 4)
    b += struct.pack("<I", len(data) + 1)
    b += data
    b += b"\x00"


@functools.lru_cache(maxsize=None)
def encoder(type_name):
    """A function ``values -> bytes`` serialising messages of ``type_name`` (``pkg/msg/Type``)."""
    type_name = ros_types.normalize(type_name)
    gen = _Generator()
    top = gen.function(type_name)
    exec(compile("\n".join(gen.lines), f"<cdr encoder of {type_name}>", "exec"), gen.env)  # noqa: S102
    enc = gen.env[top]

    def serialize(values):
        b = bytearray(ENCAPSULATION)
        try:
            enc(values, b)
        except (KeyError, TypeError, struct.error) as exc:
            raise CdrError(f"{type_name}: cannot serialise {exc!r}") from None
        return bytes(b)

    return serialize


def serialize(type_name, values):
    """CDR bytes of one message of ``type_name`` given as a mapping of its fields (module docstring)."""
    return encoder(type_name)(values)


def values_of(msg):
    """The mapping form of an rclpy message (nested messages as mappings, arrays as lists)."""
    out = {}
    for name in msg.get_fields_and_field_types():
        v = getattr(msg, name)
        if hasattr(v, "get_fields_and_field_types"):
            v = values_of(v)
        elif isinstance(v, list | tuple) and v and hasattr(v[0], "get_fields_and_field_types"):
            v = [values_of(x) for x in v]
        elif not isinstance(v, str | bytes | bool | int | float):
            v = list(v)  # numpy arrays and array.array
        out[name] = v
    return out


def message_bytes(msg):
    """The CDR bytes of an rclpy message, zero-padded: what a node publishes (``publisher.publish(bytes)``) so
    that the same message gives the same bytes on the wire and in a bag every run."""
    return serialize(ros_types.type_name_of(msg), values_of(msg))
