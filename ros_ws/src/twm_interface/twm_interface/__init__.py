"""How twm-emu declares and checks its inputs (pure Python: no rclpy, no message packages).

:mod:`.fields`: :class:`Field` (type, unit, allowed range, meaning) grouped into an :class:`Interface` per
input, the one checker, and :class:`Refused`, whose text names field, value and range. :mod:`.counts`:
:class:`InputCounts`, the exact counts of taken, refused and lost inputs a node reports. :mod:`.cdr`:
zero-padded CDR serialisation (the same message, the same bytes), from the type descriptions of
:mod:`.ros_types`.
"""

from .counts import InputCounts, publisher_id, sequence_number
from .fields import KINDS, Field, Interface, Refused, did_you_mean, unknown_name, value_text

__all__ = ["KINDS", "Field", "InputCounts", "Interface", "Refused", "did_you_mean", "publisher_id",
           "sequence_number", "unknown_name", "value_text"]
