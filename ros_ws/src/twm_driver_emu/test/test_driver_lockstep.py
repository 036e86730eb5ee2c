"""The lockstep gate of the driver node (pure bookkeeping, docs/DESIGN.md "Time and lockstep")."""

from twm_driver_emu.lockstep import LockstepGate


def test_without_sync_every_feedback_is_processed_at_once():
    gate = LockstepGate(False, ("encoder",))
    assert gate.offer_feedback(1.0, "fb1") == ["fb1"]
    assert gate.pending is None


def test_with_sync_the_update_waits_for_the_command_of_its_step():
    gate = LockstepGate(True, ("encoder", "temperature"))
    assert gate.offer_feedback(0.01, "fb1") == []
    assert gate.waiting_for() == ["driver_command"]
    assert gate.offer_command(0.0) == []  # an older command does not release it
    assert gate.offer_command(0.01) == ["fb1"]
    assert gate.offer_command(0.02) == []  # a command ahead of the feedback: the next one goes at once
    assert gate.offer_feedback(0.02, "fb2") == ["fb2"]


def test_inputs_in_lockstep_are_waited_for_slower_ones_are_not():
    gate = LockstepGate(True, ("encoder", "temperature"))
    gate.offer_aux("encoder", 0.01)
    gate.offer_command(0.01)
    assert gate.offer_feedback(0.01, "fb1") == ["fb1"]  # first step: nothing known to be in lockstep yet
    gate.offer_command(0.02)
    assert gate.offer_feedback(0.02, "fb2") == []  # the encoder published at 0.01: it is in lockstep
    assert gate.waiting_for() == ["encoder"]
    assert gate.offer_aux("temperature", 0.0) == []  # temperature is slower: never waited for
    assert gate.offer_aux("encoder", 0.02) == ["fb2"]


def test_the_first_step_waits_for_the_inputs_expected_to_deliver_it():
    # at t = 0 nothing is known from stamps: an input whose publisher is on the graph is waited for, so the
    # first update never depends on whether the model's temperature sample came before its feedback
    gate = LockstepGate(True, ("encoder", "temperature"))
    gate.expect(["temperature"])
    gate.offer_command(0.0)
    assert gate.offer_feedback(0.0, "fb0") == []
    assert gate.waiting_for() == ["temperature"]
    assert gate.offer_aux("temperature", 0.0) == ["fb0"]
    gate.expect([])  # after the first step stamps decide
    assert gate.aux_lockstep["temperature"] is True


def test_a_newer_feedback_or_the_timeout_releases_a_waiting_one():
    gate = LockstepGate(True)
    gate.offer_feedback(0.01, "fb1")
    assert gate.offer_feedback(0.02, "fb2") == ["fb1"]
    assert gate.expire() == "fb2"
    assert gate.expire() is None


def test_the_same_feedback_again_does_not_release_the_waiting_one():
    # the model publishes its outputs again every 0.5 s while it waits for the step's DriveCommand; a late
    # upstream's first command must still find its step waiting
    gate = LockstepGate(True)
    assert gate.offer_feedback(0.0, "fb0") == []
    assert gate.offer_feedback(0.0, "fb0 again") == []
    assert gate.waiting_for() == ["driver_command"]
    assert gate.offer_command(0.0) == ["fb0"]


def test_after_a_timeout_the_gate_stops_waiting_for_commands_until_one_arrives():
    gate = LockstepGate(True)
    gate.offer_feedback(0.01, "fb1")
    assert gate.expire(timed_out=True) == "fb1"
    assert gate.offer_feedback(0.02, "fb2") == ["fb2"]  # upstream gone: no more waiting
    gate.offer_command(0.02)
    assert gate.offer_feedback(0.03, "fb3") == []  # it is back: lockstep again
