"""Declared inputs: each field an interface takes, with its type, unit and allowed values, and one checker.

An :class:`Interface` is the set of fields of one input: a topic's message, a service request, a node's
parameters, a section of a scenario file. Each :class:`Field` says its kind, its unit (SI, except degC for
temperatures, as the messages), its allowed range or choices and what it means. :meth:`Interface.check`
returns a value as the field's type or raises :class:`Refused`, whose text names the field, the value and
what is allowed; an unknown name is refused with the nearest known one (did you mean ...?). Nodes, service
handlers, parameter callbacks, the in-process engine and the scenario parser all check through here, and the
README's tables are printed from the same declarations.
"""

import difflib
import functools
import math
from dataclasses import dataclass, replace

#: Kinds of value: a float, an integer, a bool, a string, a list of floats; a mapping or a list whose content
#: the caller checks (a section of a file).
KINDS = ("float", "int", "bool", "str", "floats", "map", "list")


_NO_VALUE = object()


class Refused(ValueError):
    """An input refused: ``field`` (its qualified name), ``value`` and ``reason`` (what is allowed); its text
    is ``field = value: reason`` (``field: reason`` when there is no value to show, e.g. an unknown name)."""

    def __init__(self, field, value=_NO_VALUE, reason=""):
        shown = "" if value is _NO_VALUE else f" = {value_text(value)}"
        super().__init__(f"{field}{shown}: {reason}")
        self.field, self.value, self.reason = field, None if value is _NO_VALUE else value, reason


def value_text(value):
    """A value as a refusal shows it: floats with 6 significant digits, strings quoted, lists shortened."""
    if isinstance(value, float):
        return f"{value:.6g}"
    if isinstance(value, (list, tuple)):
        items = ", ".join(value_text(v) for v in value[:6])
        return f"[{items}{', ...' if len(value) > 6 else ''}]"
    if isinstance(value, (bytes, bytearray)):
        return f"<{len(value)} bytes>"
    text = repr(value)
    return text if len(text) <= 80 else text[:77] + "..."


def _num(x):
    return str(int(x)) if float(x).is_integer() and abs(x) < 1e16 else f"{x:g}"


def did_you_mean(name, known):
    """`` (did you mean 'x'?)`` for the nearest of the ``known`` names, or ``""``."""
    hint = difflib.get_close_matches(str(name), [str(k) for k in known], n=1, cutoff=0.6)
    return f" (did you mean {hint[0]!r}?)" if hint else ""


def unknown_name(name, known):
    """Why ``name`` is refused: unknown, with the nearest known name, else the known ones (up to 12)."""
    known = [str(k) for k in known]
    hint = did_you_mean(name, known)
    if hint or not known:
        return "unknown" + hint
    return "unknown; known: " + ", ".join(known[:12]) + (", ..." if len(known) > 12 else "")


@dataclass(frozen=True)
class Field:
    """One declared input field.

    Parameters
    ----------
    name : str
    kind : str
        One of :data:`KINDS`. ``float`` takes ints too (returned as float); ``int`` takes integral floats.
    unit : str
        Unit of the value: SI (``V``, ``Hz``, ``N m``, ``rad/s``, ...), ``degC`` for temperatures, ``""`` when
        dimensionless.
    low, high : float, optional
        Bounds of a number (of every element of ``floats``); None: unbounded on that side (finite always).
    low_open, high_open : bool
        The bound itself is excluded.
    choices : tuple
        The allowed values (strings or integers), when the field is a choice.
    also : tuple
        Values allowed outside the range (``fixed_frequency`` 0: the preset's default).
    nan : str
        Non-empty: NaN is allowed, and means this (``"not available"``).
    min_items : int
        ``floats``: the least number of elements.
    default : object
        The value when the field is not given (documentation; the caller applies it).
    text : str
        What the field means, one line.
    """

    name: str
    kind: str
    unit: str = ""
    low: float | None = None
    high: float | None = None
    low_open: bool = False
    high_open: bool = False
    choices: tuple = ()
    also: tuple = ()
    nan: str = ""
    min_items: int = 0
    default: object = None
    text: str = ""

    def __post_init__(self):
        if self.kind not in KINDS:
            raise ValueError(f"field {self.name}: kind {self.kind!r} is not one of {KINDS}")

    @functools.lru_cache(maxsize=64)  # noqa: B019 - fields are immutable declarations that live for the process
    def within(self, low=None, high=None):
        """This field with other bounds (a range known only at run time, e.g. the preset's drive band)."""
        return replace(self, low=self.low if low is None else float(low), high=self.high if high is None else float(high))

    # ---- what is allowed, as text ----------------------------------------------------------------------
    def allowed(self):
        """What the field accepts, e.g. ``[0, 400] V``, ``> 0 s``, ``one of natural, forced_air``."""
        if self.kind == "bool":
            return "true or false"
        if self.kind in ("map", "list"):
            return "a mapping" if self.kind == "map" else "a list"
        if self.choices:
            return "one of " + ", ".join(str(c) for c in self.choices)
        if self.kind == "str":
            return "a string"
        text = self._range()
        if self.kind == "floats":
            text = f"list of >= {self.min_items} numbers, each {text}" if self.min_items else f"list of numbers, each {text}"
        return text

    def _range(self):
        """The allowed numbers as text (of each element, for a list)."""
        unit = f" {self.unit}" if self.unit else ""
        lo, hi = self.low, self.high
        if lo is not None and lo == hi:
            text = f"only {_num(lo)}{unit}"
        elif lo is not None and hi is not None:
            text = f"{'(' if self.low_open else '['}{_num(lo)}, {_num(hi)}{')' if self.high_open else ']'}{unit}"
        elif lo is not None:
            text = f"{'>' if self.low_open else '>='} {_num(lo)}{unit}"
        elif hi is not None:
            text = f"{'<' if self.high_open else '<='} {_num(hi)}{unit}"
        else:
            text = f"finite{unit and ' [' + self.unit + ']'}"
        if self.kind == "int":
            text = "integer " + text
        if self.also:
            text = " or ".join(_num(a) for a in self.also) + " or " + text
        if self.nan:
            text += f" or NaN ({self.nan})"
        return text

    # ---- the check ---------------------------------------------------------------------------------------
    def check(self, value, where=None):
        """``value`` as this field's type; raises :class:`Refused` (named ``where``, default the field's name)."""
        where = self.name if where is None else where
        kind = self.kind
        if kind == "bool":
            if not isinstance(value, bool):
                raise Refused(where, value, "must be true or false")
            return value
        if kind in ("map", "list"):
            if not isinstance(value, dict if kind == "map" else list):
                raise Refused(where, value, f"must be {self.allowed()}")
            return value
        if kind == "str":
            if not isinstance(value, str):
                raise Refused(where, value, "must be a string")
            if self.choices and value not in self.choices:
                raise Refused(where, value, self.allowed() + did_you_mean(value, self.choices))
            return value
        if kind == "floats":
            if not isinstance(value, (list, tuple)):
                raise Refused(where, value, f"must be a {self.allowed()}")
            if len(value) < self.min_items:
                raise Refused(where, value, f"must be a {self.allowed()}")
            return tuple(self._number(v, f"{where}[{i}]", self._range) for i, v in enumerate(value))
        return self._number(value, where, self.allowed)

    def _number(self, value, where, allowed):
        """``value`` checked as a number; ``allowed()`` words the range in a refusal (only then: it is text)."""
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise Refused(where, value, f"must be a number, {allowed()}")
        if self.kind == "int":
            if isinstance(value, float) and not value.is_integer():
                raise Refused(where, value, f"must be an {allowed()}")
            value = int(value)
            if self.choices:
                if value not in self.choices:
                    raise Refused(where, value, allowed())
                return value
        else:
            value = float(value)
            if math.isnan(value) and self.nan:
                return value
        if value in self.also:
            return value
        if not math.isfinite(value):
            raise Refused(where, value, f"must be finite, {allowed()}")
        lo, hi = self.low, self.high
        if ((lo is not None and (value < lo or (self.low_open and value == lo)))
                or (hi is not None and (value > hi or (self.high_open and value == hi)))):
            raise Refused(where, value, f"outside {allowed()}")
        return value


class Interface:
    """The declared fields of one input (a message, a request, a node's parameters), by name.

    ``name`` qualifies the fields in refusals (``DriverCommand.speed_setpoint``); ``text`` says what it is.
    """

    def __init__(self, name, fields, text=""):
        self.name = name
        self.text = text
        self.fields = {}
        for f in fields:
            if f.name in self.fields:
                raise ValueError(f"{name}: field {f.name} declared twice")
            self.fields[f.name] = f

    def __contains__(self, name):
        return name in self.fields

    def __getitem__(self, name):
        return self.fields[name]

    def __iter__(self):
        return iter(self.fields.values())

    def __len__(self):
        return len(self.fields)

    def qualified(self, name):
        return f"{self.name}.{name}" if self.name else name

    def field(self, name):
        """The field ``name``; :class:`Refused` (with the nearest known name) if there is none."""
        try:
            return self.fields[name]
        except (KeyError, TypeError):
            raise Refused(self.qualified(name), reason=unknown_name(name, self.fields)) from None

    def check(self, name, value):
        """``value`` of field ``name``, checked (:meth:`Field.check`)."""
        return self.field(name).check(value, self.qualified(name))

    def check_all(self, values):
        """Every ``{name: value}`` checked, in order; the first refusal raises."""
        return {name: self.check(name, value) for name, value in values.items()}

    def defaults(self):
        return {f.name: f.default for f in self}
