"""When the driver node may run its control update on a feedback sample (docs/DESIGN.md, "Time and lockstep").

Pure bookkeeping, no ROS. The node runs one control update per ElectricalFeedback sample stamped t. With
``sync`` (stepping runs: ``use_sim_time`` and the ``command_sync`` parameter) the update waits until

* a DriverCommand stamped >= t has arrived (the upstream's command for this step), and
* every auxiliary input that is in lockstep with the feedback (the encoder's joint_states, the temperature:
  an input whose latest sample carried the previous feedback's stamp) has delivered its sample stamped >= t.

Auxiliary inputs published more slowly than the feedback are not waited for; the update uses their newest
sample stamped <= t. Without ``sync`` every feedback is processed on arrival. :meth:`expire` lets the node
give up waiting after a wall-clock timeout (a missing upstream must not hang a run forever); after that the
gate stops waiting for commands (the upstream is taken as gone) until the next command arrives, so a run
without its upstream steps on at full speed and the driver's command timeout turns the output off.
"""

import math


class LockstepGate:
    def __init__(self, sync, aux_names=()):
        self.sync = bool(sync)
        self.pending = None  # (t, payload)
        self.command_stamp = -math.inf
        self.aux_last = {name: -math.inf for name in aux_names}
        self.aux_lockstep = dict.fromkeys(aux_names, False)
        self.last_t = None
        self.upstream_gone = False

    def offer_feedback(self, t, payload):
        """A feedback sample arrived; returns the samples ready to process now, oldest first.

        A sample stamped at or before the waiting one is the model publishing its outputs again while it
        waits (a late peer may have missed them): it does not overtake, the waiting one goes on waiting.
        """
        if self.pending is not None and t <= self.pending[0]:
            return []
        ready = []
        if self.pending is not None:  # a newer sample overtakes a waiting one: process the old one as it is
            ready.append(self.pending[1])
            self._done(self.pending[0])
            self.pending = None
        if self.last_t is not None:
            for name in self.aux_lockstep:
                self.aux_lockstep[name] = self.aux_last[name] >= self.last_t
        self.pending = (t, payload)
        return ready + self._release()

    def expect(self, names):
        """Before the first step: the auxiliary inputs that will deliver a sample stamped with it (a publisher
        of theirs is on the graph). The first step waits for those as for inputs in lockstep (nothing is
        learnt from stamps yet); later steps learn it from the stamps."""
        if self.last_t is None:
            for name in self.aux_lockstep:
                self.aux_lockstep[name] = name in names

    def offer_command(self, t):
        self.command_stamp = max(self.command_stamp, t)
        self.upstream_gone = False
        return self._release()

    def offer_aux(self, name, t):
        self.aux_last[name] = max(self.aux_last[name], t)
        return self._release()

    def waiting_for(self):
        """What the pending sample waits for (empty when nothing is pending)."""
        if self.pending is None:
            return []
        t = self.pending[0]
        missing = []
        if self.sync and self.command_stamp < t and not self.upstream_gone:
            missing.append("driver_command")
        if self.sync:
            missing += [n for n, lock in self.aux_lockstep.items() if lock and self.aux_last[n] < t]
        return missing

    def expire(self, timed_out=False):
        """Give up waiting (``timed_out``: after the wall-clock timeout); returns the pending payload or None."""
        if self.pending is None:
            return None
        if timed_out and "driver_command" in self.waiting_for():
            self.upstream_gone = True
        t, payload = self.pending
        self.pending = None
        self._done(t)
        return payload

    def _release(self):
        if self.pending is None or self.waiting_for():
            return []
        return [self.expire()]

    def _done(self, t):
        self.last_t = t if self.last_t is None else max(self.last_t, t)
