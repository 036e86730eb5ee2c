"""Exact counts of what a node's inputs brought: messages (or calls) taken, refused and lost, per input.

A refused input is counted and its :class:`~twm_interface.fields.Refused` kept, for the node to report (as a
diagnostic naming field, value and range) and to show as the last refusal. A lost message is one a publisher
sent that the node never took: a subscription's queue overflowed, or the middleware dropped it. Each taken
message carries its publisher's id and the publisher's sequence number (``publication_sequence_number``,
counting from 1 at the publisher's first message); a gap between two numbers of one publisher, and the
numbers before the first one taken, are lost messages. So messages published before the subscription
matched count as lost too: every message sent is taken, refused, repeated or counted lost. Without sequence
numbers (a middleware that gives none) nothing is counted lost.

A repeat is a lockstep re-send: a stepping model that waits long for its command publishes the step's outputs
again (a peer may have missed them), and a peer that had answered them answers again with the same message.
A repeat is not a new input: it is dropped, counted in ``repeats`` but not in the diagnostics, so that what a
stepping run records does not depend on the wall-clock timing that caused the re-send.
"""


class InputCounts:
    """Per input (``names``): ``taken``, ``refused`` and ``lost`` counts, the ``last`` refusal text, and the
    refusals not yet reported (:meth:`reports`)."""

    def __init__(self, names):
        self.taken = dict.fromkeys(names, 0)
        self.refused = dict.fromkeys(names, 0)
        self.lost = dict.fromkeys(names, 0)
        self.repeats = dict.fromkeys(names, 0)
        self.last = ""
        self._sequence = {}  # (input, publisher id) -> the last sequence number taken
        self._reports = []
        self._last_offer = {}  # input -> (stamp, fields) of the last message offered (:meth:`repeat`)

    def sequence(self, name, publisher, number):
        """A message of input ``name`` from ``publisher`` (any hashable id) with sequence ``number`` (None:
        unknown) was taken: counts the messages of that publisher lost before it; returns how many."""
        if number is None:
            return 0
        key = (name, publisher)
        last = self._sequence.get(key, 0)
        self._sequence[key] = max(last, number)
        gap = max(number - last - 1, 0)
        self.lost[name] += gap
        return gap

    def repeat(self, name, stamp, fields):
        """True (and counted in ``repeats``) when a message of input ``name`` stamped ``stamp`` with ``fields``
        (compared by their ``repr``, so NaN equals NaN) is the last one offered here again: a re-send, to drop
        (module docstring)."""
        last = self._last_offer.get(name)
        if last is not None and last[0] == stamp and repr(last[1]) == repr(fields):
            self.repeats[name] += 1
            return True
        self._last_offer[name] = (stamp, fields)
        return False

    def take(self, name):
        """One ``name`` input accepted."""
        self.taken[name] += 1

    def refuse(self, name, refused):
        """One ``name`` input refused for ``refused`` (a :class:`~twm_interface.fields.Refused` or its text);
        returns the text."""
        self.refused[name] += 1
        self.last = f"{name}: {refused}"
        self._reports.append(self.last)
        return self.last

    def reports(self):
        """The refusals since the last call, oldest first (each ``input: field = value: reason``)."""
        out, self._reports = self._reports, []
        return out

    def values(self):
        """Diagnostic values: ``<input>_taken``, ``_refused``, ``_lost`` for each input, and ``last_refusal``."""
        out = {}
        for name in self.taken:
            out |= {f"{name}_taken": self.taken[name], f"{name}_refused": self.refused[name],
                    f"{name}_lost": self.lost[name]}
        out["last_refusal"] = self.last
        return out


def publisher_id(info):
    """A hashable publisher id from an rclpy MessageInfo (its ``publisher_gid`` data), or None."""
    gid = (info or {}).get("publisher_gid")
    return None if gid is None else bytes(gid.get("data", b""))


def sequence_number(info):
    """The publisher's sequence number of a message from an rclpy MessageInfo, or None when not given."""
    number = (info or {}).get("publication_sequence_number")
    return number if isinstance(number, int) and 0 < number < 2**63 else None
