"""The foot switches through the C servo: debounced touch-down / lift-off events and the stance count.

A new switch state is accepted once it has held for N consecutive samples
(DebounceParams.samples); the event is reported in that N-th sample and
stamped with the time, hip and crank angle of the first one. Every
touch-down starts stance step_index + 1 (n of eqs. 2-4); a lift-off carries
the stance it ends. Within one sample, lift-offs come before touch-downs.
"""
import sys
from pathlib import Path

import pytest

from lls_control.contact_events import DebounceParams, EventKind
from lls_control.leg_servo import ServoConfig

sys.path.insert(0, str(Path(__file__).resolve().parent))   # servo_rig.py, next to this file
from servo_rig import DT, T, TD_CRANK, Rig  # noqa: E402


def debounced(samples):
    return ServoConfig(step_period=T, debounce=DebounceParams(samples=samples))


def positions(k):
    """Joint angles that differ at every sample (left hip, left crank, right hip, right crank)."""
    return (2.1 + 0.01 * k, TD_CRANK + 0.1 * k, -1.04 - 0.01 * k, TD_CRANK - 0.1 * k)


@pytest.mark.parametrize('lifting, landing', [('left', 'right'), ('right', 'left')])
def test_a_swap_gives_the_liftoff_then_the_touchdown_in_the_nth_sample_stamped_at_the_first(lifting, landing):
    start = (True, False) if lifting == 'left' else (False, True)
    rig = Rig(start, positions(0), debounced(3))
    assert rig.run(5, q=positions(0)) == []
    reported = []
    for k in range(5, 10):                               # the feet swap from sample 5 on
        events = rig.sample(contacts=start[::-1], q=positions(k))
        reported += [(k, e) for e in events]
    assert [(k, e.kind, e.side) for k, e in reported] == [(7, EventKind.LIFTOFF, lifting),
                                                         (7, EventKind.TOUCHDOWN, landing)]
    hip = {'left': 0, 'right': 2}
    for _, e in reported:
        assert e.time == pytest.approx(5 * DT)           # the first sample's time, hip and crank angles
        assert e.hip_angle == positions(5)[hip[e.side]]
        assert e.crank_angle == positions(5)[hip[e.side] + 1]
        assert e.yaw is None                             # no gyro
    assert [e.step_index for _, e in reported] == [0, 1]
    assert rig.servo.step_index == 1
    assert rig.servo.contact(landing) and not rig.servo.contact(lifting)


@pytest.mark.parametrize('samples', [1, 2, 4])
def test_a_change_is_accepted_after_exactly_the_debounce_samples(samples):
    rig = Rig((True, False), config=debounced(samples))
    rig.run(3)
    reported = [(k, e) for k in range(3, 12) for e in rig.sample(contacts=(True, True))]
    assert [(k, e.kind, e.side, e.time) for k, e in reported] == [
        (3 + samples - 1, EventKind.TOUCHDOWN, 'right', pytest.approx(3 * DT))]
    assert rig.servo.in_stance('right')


def test_bounces_shorter_than_the_debounce_are_ignored():
    rig = Rig((True, False), config=debounced(3))
    pattern = [(True, False)] * 3 + [(False, False)] * 2 + [(True, False)] * 5 + [(True, True)] * 2 + [(True, False)]
    events = [e for contacts in pattern for e in rig.sample(contacts=contacts)]
    assert events == []
    assert rig.servo.contact('left') and not rig.servo.contact('right')
    assert rig.servo.in_stance('left') and not rig.servo.in_stance('right') and rig.servo.step_index == 0


def test_a_bounce_restarts_the_count_and_the_stamp():
    rig = Rig((True, False), config=debounced(3))
    rig.run(2)
    pattern = [(True, True)] * 2 + [(True, False)] + [(True, True)] * 3     # samples 2-3, a bounce, then 5-7
    reported = []
    for k, contacts in enumerate(pattern, start=2):
        reported += [(k, e) for e in rig.sample(contacts=contacts)]
    assert [(k, e.kind, e.time) for k, e in reported] == [(7, EventKind.TOUCHDOWN, pytest.approx(5 * DT))]


def test_the_step_index_counts_touchdowns_and_a_liftoff_carries_the_stance_it_ends():
    rig = Rig((True, False), config=debounced(1))
    events = []
    for _ in range(3):
        events += rig.run(4, contacts=(True, False))
        events += rig.run(4, contacts=(False, True))
    touchdowns = [e for e in events if e.kind == EventKind.TOUCHDOWN]
    liftoffs = [e for e in events if e.kind == EventKind.LIFTOFF]
    assert len(touchdowns) == 5 and len(liftoffs) == 5   # 3 swaps to the right, 2 back to the left
    assert [e.step_index for e in touchdowns] == [1, 2, 3, 4, 5]
    assert [e.step_index for e in liftoffs] == [0, 1, 2, 3, 4]
    assert [e.side for e in touchdowns] == ['right', 'left', 'right', 'left', 'right']
    assert rig.servo.step_index == 5
