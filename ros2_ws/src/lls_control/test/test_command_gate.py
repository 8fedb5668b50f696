"""CommandGate: in lockstep a touch-down after a closed stance waits for the command answering that stance."""
from lls_control.command_gate import CommandGate, CommandGateParams
from lls_control.contact_events import EventKind, LegEvent

AWAIT = CommandGateParams(await_answer=True, timeout=2.0)


def touchdown(side, step, t):
    return LegEvent(EventKind.TOUCHDOWN, side, t, 0.0, step)


def liftoff(side, step, t):
    return LegEvent(EventKind.LIFTOFF, side, t, 0.0, step)


def offer(gate, event, now=0.0):
    return gate.offer(event, (event.kind.value, event.step_index), now)


def test_without_await_every_event_is_planned_at_once():
    gate = CommandGate()
    assert offer(gate, touchdown('right', 1, 0.18)) == [('touchdown', 1)]
    assert offer(gate, liftoff('right', 1, 0.35)) == [('liftoff', 1)]
    assert offer(gate, touchdown('left', 2, 0.35)) == [('touchdown', 2)]
    assert gate.holds == 0 and gate.awaited is None


def test_the_touchdown_after_a_closed_stance_waits_for_a_command_stamped_at_its_lift_off():
    gate = CommandGate(AWAIT)
    assert offer(gate, touchdown('right', 1, 0.18)) == [('touchdown', 1)]     # no stance closed yet
    assert offer(gate, liftoff('right', 1, 0.35)) == [('liftoff', 1)]         # lift-offs never wait
    assert offer(gate, touchdown('left', 2, 0.35)) == []
    assert gate.awaited == 0.35 and gate.holds == 1
    assert gate.on_command(0.18) == []                                       # the answer to an older stance
    assert gate.on_command(0.35) == [('touchdown', 2)]
    assert gate.awaited is None and gate.holds == 1 and gate.timeouts == 0


def test_events_behind_a_held_touchdown_keep_their_order():
    gate = CommandGate(AWAIT)
    offer(gate, touchdown('right', 1, 0.18))
    offer(gate, liftoff('right', 1, 0.35))
    assert offer(gate, touchdown('left', 2, 0.35)) == []
    assert offer(gate, liftoff('left', 2, 0.53)) == []
    # the lift-off of stance 2, released behind its touch-down, closes it: stance 3 waits for its answer
    assert offer(gate, touchdown('right', 3, 0.53)) == []
    assert gate.on_command(0.35) == [('touchdown', 2), ('liftoff', 2)]
    assert gate.awaited == 0.53 and gate.holds == 2
    assert gate.on_command(0.53) == [('touchdown', 3)]


def test_an_answer_that_came_first_lets_the_touchdown_through():
    gate = CommandGate(AWAIT)
    offer(gate, touchdown('right', 1, 0.18))
    offer(gate, liftoff('right', 1, 0.35))
    assert gate.on_command(0.35) == []
    assert offer(gate, touchdown('left', 2, 0.35)) == [('touchdown', 2)]
    assert gate.holds == 0


def test_a_lift_off_without_its_touch_down_closes_no_stance():
    """leg_odometry publishes no /odom for it, so no answer comes: nothing waits (stance 0 at start)."""
    gate = CommandGate(AWAIT)
    assert offer(gate, liftoff('left', 0, 0.18)) == [('liftoff', 0)]
    assert offer(gate, touchdown('right', 1, 0.18)) == [('touchdown', 1)]
    offer(gate, liftoff('right', 1, 0.35))
    assert offer(gate, liftoff('left', 7, 0.36)) == [('liftoff', 7)]       # unpaired: the awaited stays 0.35
    assert offer(gate, touchdown('left', 2, 0.36)) == []
    assert gate.awaited == 0.35


def test_stamps_a_nanosecond_apart_are_the_same_lift_off():
    gate = CommandGate(AWAIT)
    offer(gate, touchdown('right', 1, 0.18))
    offer(gate, liftoff('right', 1, 0.35))
    offer(gate, touchdown('left', 2, 0.35))
    assert gate.on_command(0.35 - 1e-9) == [('touchdown', 2)]


def test_a_hold_longer_than_the_timeout_lets_the_events_go_with_the_last_command():
    gate = CommandGate(CommandGateParams(await_answer=True, timeout=2.0))
    offer(gate, touchdown('right', 1, 0.18), now=10.0)
    offer(gate, liftoff('right', 1, 0.35), now=10.1)
    assert offer(gate, touchdown('left', 2, 0.35), now=10.2) == []
    assert gate.expire(12.1) == []
    assert gate.expire(12.2) == [('touchdown', 2)]
    assert gate.timeouts == 1 and gate.awaited is None
    assert gate.expire(20.0) == []                                          # nothing held: nothing to expire


def test_a_stance_closed_after_a_timeout_waits_for_its_own_answer():
    gate = CommandGate(AWAIT)
    offer(gate, touchdown('right', 1, 0.18), now=0.0)
    offer(gate, liftoff('right', 1, 0.35), now=0.0)
    offer(gate, touchdown('left', 2, 0.35), now=0.0)
    assert gate.expire(5.0) == [('touchdown', 2)]
    offer(gate, liftoff('left', 2, 0.53), now=5.0)
    assert offer(gate, touchdown('right', 3, 0.53), now=5.0) == []
    assert gate.awaited == 0.53


def test_the_timeout_counts_from_when_the_held_touchdown_came():
    gate = CommandGate(AWAIT)
    offer(gate, touchdown('right', 1, 0.18), now=0.0)
    offer(gate, liftoff('right', 1, 0.35), now=0.0)
    offer(gate, touchdown('left', 2, 0.35), now=0.0)
    offer(gate, liftoff('left', 2, 0.53), now=1.5)
    offer(gate, touchdown('right', 3, 0.53), now=1.9)
    assert gate.on_command(0.35) == [('touchdown', 2), ('liftoff', 2)]      # at 1.9 s; stance 3 now waits
    assert gate.expire(2.5) == []                                          # 0.6 s after it came
    assert gate.expire(3.9) == [('touchdown', 3)]


def gate_holding_stance_2():
    """A gate whose touch-down of stance 2 (at wall time 0) waits for the answer to stance 1 (lift-off 0.35 s)."""
    gate = CommandGate(AWAIT)
    offer(gate, touchdown('right', 1, 0.18), now=0.0)
    offer(gate, liftoff('right', 1, 0.35), now=0.0)
    assert offer(gate, touchdown('left', 2, 0.35), now=0.0) == []
    return gate


def test_the_hold_does_not_time_out_while_no_command_source_is_matched():
    """The follower saw the planner, the planner's reader has not matched the follower's writer yet: the
    answer cannot have been lost, so the 2 s count starts once a source is matched."""
    gate = gate_holding_stance_2()
    assert gate.expire(1.0, answerable=False) == []
    assert gate.expire(5.0, answerable=False) == []                        # 5 s unmatched: still held
    assert gate.expire(6.9, answerable=True) == []                         # matched since 5.0: 1.9 s
    assert gate.on_command(0.35) == [('touchdown', 2)]                     # the source's answer
    assert gate.timeouts == 0


def test_once_matched_the_timeout_counts_from_the_last_unmatched_check():
    gate = gate_holding_stance_2()
    assert gate.expire(3.0, answerable=False) == []
    assert gate.expire(4.9, answerable=True) == []
    assert gate.expire(5.0, answerable=True) == [('touchdown', 2)]
    assert gate.timeouts == 1
