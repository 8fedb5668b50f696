"""The bridge's pure supervision pieces and the tick pairing, against hand-made timelines."""
import math

import numpy as np
import pytest

from lls_control.tick_sync import TickSynchronizer
from lls_sim.bridge.command_supervision import CommandSupervisor, LatencyStats


def test_lockstep_gate_names_the_late_source():
    sup = CommandSupervisor(['crank_controller', 'swing_controller'], timeout=0.05)
    assert sup.missing(1000) == ['crank_controller', 'swing_controller']
    sup.record('swing_controller', 1000, ['left_hip', 'right_hip'], now=0.0)
    assert sup.missing(1000) == ['crank_controller'] and not sup.answered_all(1000)
    sup.record('crank_controller', 1000, ['left_crank'], now=0.001)
    assert sup.answered_all(1000)
    assert sup.missing(2000) == ['crank_controller', 'swing_controller']   # a new tick


def test_silent_source_expires_once_and_comes_back():
    sup = CommandSupervisor(['a', 'b'], timeout=0.05)
    sup.record('a', 1, ['j1'], now=1.00)
    sup.record('b', 1, ['j2'], now=1.00)
    assert sup.expired(now=1.04, since=0.0) == []
    sup.record('a', 2, ['j1'], now=1.06)
    newly = sup.expired(now=1.061, since=0.0)
    assert [s.name for s in newly] == ['b'] and newly[0].joints == {'j2'}
    assert sup.expired(now=1.2, since=0.0) == [] or sup.silent_sources() == ['a', 'b']
    assert sup.record('b', 3, ['j2'], now=1.3) is True      # it was silent: back
    assert 'b' not in sup.silent_sources()


def test_never_heard_source_counts_from_arming():
    sup = CommandSupervisor(['a'], timeout=0.05)
    assert not sup.ever_heard_all()
    assert sup.expired(now=10.04, since=10.0) == []
    assert [s.name for s in sup.expired(now=10.06, since=10.0)] == ['a']


def test_supervisor_rejects_bad_settings():
    with pytest.raises(ValueError, match='timeout'):
        CommandSupervisor(['a'], timeout=0.0)
    with pytest.raises(ValueError, match='source'):
        CommandSupervisor([], timeout=1.0)


def test_latency_percentiles_match_numpy_on_a_wrapped_window():
    stats = LatencyStats(window=100)
    assert math.isnan(stats.percentile(50))
    data = np.random.default_rng(3).exponential(1e-3, 250)
    for x in data:
        stats.add(x)
    assert stats.count == 250
    assert stats.percentile(99) == pytest.approx(np.percentile(data[150:], 99))


def test_tick_pairs_complete_in_any_order_and_drop_stale():
    sync = TickSynchronizer()
    assert sync.add('foot_contact', 10, 'fc10') is None
    assert sync.add('joint_states', 20, 'js20') is None          # tick 10's joint state was lost
    assert sync.add('foot_contact', 20, 'fc20') == (20, {'joint_states': 'js20', 'foot_contact': 'fc20'})
    assert sync.dropped == 1                                       # the unpaired tick 10
    assert sync.add('joint_states', 10, 'late') is None            # older than the last complete tick
    assert sync.add('joint_states', 20, 'resend') is None          # a repeat of the last tick
    assert sync.last_complete_ns == 20
    with pytest.raises(ValueError, match='unknown sample kind'):
        sync.add('odom', 30, None)


def test_summary_without_ground_truth_counts_strides_from_events():
    """On the robot (no odometry) strides and stride frequency still come from the events."""
    from lls_control.contact_events import EventKind, LegEvent
    from lls_sim.run_summary import summarise

    events, t = [], 0.0
    for n in range(1, 21):                        # 20 stances of 0.16 s, alternating legs
        side = 'right' if n % 2 else 'left'
        events.append(LegEvent(EventKind.TOUCHDOWN, side, t, 0.0, n))
        t += 0.16
        events.append(LegEvent(EventKind.LIFTOFF, side, t, 0.0, n))
    empty = {k: np.array([]) for k in ('t', 'x', 'y', 'vx', 'vy', 'yaw', 'yaw_rate')}
    s = summarise(events, empty, 1.0, wall_time=4.0, sim_time=3.2)
    assert (s.steps, s.strides) == (20, 10)
    assert s.stride_frequency == pytest.approx(1.0 / 0.32)
    assert math.isnan(s.mean_speed)
