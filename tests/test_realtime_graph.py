"""The driver and the model as real nodes on the wall clock: what only real time can show.

Start-up in either direction from any previous state (idle, disabled, running the other way) must work every
time, and a peer paused for up to a second (an overloaded machine) must not latch a fault that only a fault
injection or a real sensor loss should cause (tests/realtime_pair.py: both nodes as processes, this process
the user sending its DriverCommand at 50 Hz).
"""

import time

import pytest
from realtime_pair import RealtimePair

from twm_msgs.msg import DriverStatus

pytestmark = [pytest.mark.ros, pytest.mark.timeout(1200)]

ROTOR = "0.115"
SPEED = 8.0  # rad/s
TRIES = 20  # starts per direction
START_S = 15.0  # s wall: a start-up sweep takes ~2 s; a loaded machine may take several times that


@pytest.fixture(scope="module")
def pair(tmp_path_factory):
    p = RealtimePair(str(tmp_path_factory.mktemp("realtime")), {"rotor": ROTOR}, {"rotor": ROTOR})
    p.set_command(enable=True, direction=1, speed_setpoint=SPEED)
    p.wait_for(lambda s: s.state == DriverStatus.STATE_TRACKING, 60.0, "the first tracking")
    yield p
    p.close()


def tracking(direction):
    return lambda s: s.state == DriverStatus.STATE_TRACKING and s.speed_setpoint * direction > 0


def faults_since(pair, t0):
    return sorted({f for m in pair.since(t0) for f in m.active_faults})


def test_starts_in_either_direction_from_any_previous_state_succeed_every_time(pair, record_property):
    """20 starts per direction, from idle (zero setpoint), from disabled and by reversing from the other
    direction, in turn: each reaches tracking in its direction without a fault (main: 2 of 10 restarts from
    idle latched a false sensor_disconnected)."""
    results = {1: [], -1: []}
    kinds = ("idle", "disabled", "reversed")
    for k in range(2 * TRIES):
        direction = 1 if k % 2 == 0 else -1
        kind = kinds[(k // 2) % 3]
        if kind == "idle":
            pair.set_command(speed_setpoint=0.0)
            pair.wait_for(lambda s: s.state == DriverStatus.STATE_IDLE and s.amplitude_a == 0.0, START_S, "idle")
        elif kind == "disabled":
            pair.set_command(enable=False)
            pair.wait_for(lambda s: s.state == DriverStatus.STATE_DISABLED, START_S, "disabled")
        else:
            pair.set_command(enable=True, speed_setpoint=SPEED, direction=-direction)
            pair.wait_for(tracking(-direction), START_S, "tracking the other way")
        t0 = time.monotonic()
        pair.set_command(enable=True, speed_setpoint=SPEED, direction=direction)
        pair.wait_for(tracking(direction), START_S, f"tracking after a start from {kind}")
        results[direction].append((kind, faults_since(pair, t0)))
    text = {d: f"{sum(not f for _, f in r)}/{len(r)}" for d, r in results.items()}
    print(f"  starts without a fault: direction +1 {text[1]}, direction -1 {text[-1]}")
    record_property("realtime_starts", f"+1 {text[1]}, -1 {text[-1]}")
    assert all(not faults for r in results.values() for _, faults in r), results


@pytest.mark.parametrize("who", ["model", "driver"])
@pytest.mark.parametrize("during", ["tracking", "reversal"])
def test_a_peer_paused_for_most_of_a_second_latches_no_fault(pair, who, during):
    """The model or the driver process stopped for 0.9 s (longer than the old 0.5 s timeouts), while tracking
    or right after a reversal began: no fault, tracking resumes in the commanded direction (main: the
    feedback timeout turned the output off, and the restart latched a false sensor_disconnected)."""
    direction = 1 if pair.status.speed_setpoint > 0 else -1
    pair.wait_for(tracking(direction), START_S, "tracking")
    t0 = time.monotonic()
    if during == "reversal":
        direction = -direction
        pair.set_command(direction=direction)
        pair.wait_for(lambda s: s.state == DriverStatus.STATE_REVERSING, START_S, "reversing")
    pair.pause(who, 0.9)
    t1 = time.monotonic()
    pair.wait_for(lambda s: tracking(direction)(s) and pair.since(t1 + 0.5), START_S, "tracking after the pause")
    assert faults_since(pair, t0) == []
    assert DriverStatus.STATE_FAULT not in {m.state for m in pair.since(t0)}
