"""The run summary: its cut at the run's duration, and its speed window after a speed step."""
import math

import numpy as np
import pytest

from lls_control.contact_events import EventKind
from lls_control.contact_events import LegEvent
from lls_sim.run_summary import bridge_caught_up, cut_at_duration, odometry_caught_up, summarise


def test_a_run_past_its_duration_is_cut_there_at_its_measured_real_time_factor():
    """10.25 s of robot time in 1.025 s of wall time (10x): the 10 s run took 1.0 s."""
    robot, wall = cut_at_duration(10.25, 1.025, 10.0)
    assert robot == 10.0
    assert wall == pytest.approx(1.0, rel=1e-12)
    assert robot / wall == pytest.approx(10.25 / 1.025, rel=1e-12)


def test_a_run_that_ended_before_its_duration_is_left_as_it_is():
    assert cut_at_duration(4.0, 0.5, 10.0) == (4.0, 0.5)
    assert cut_at_duration(10.0, 2.0, 10.0) == (10.0, 2.0)
    assert cut_at_duration(0.0, 0.0, 10.0) == (0.0, 0.0)


def stance_events(lift_offs):
    """A touch-down 0.15 s before each lift-off, left and right in turn."""
    events = []
    for n, t_lo in enumerate(lift_offs):
        side = ('left', 'right')[n % 2]
        events += [LegEvent(EventKind.TOUCHDOWN, side, t_lo - 0.15, 0.3, n),
                   LegEvent(EventKind.LIFTOFF, side, t_lo, -0.3, n)]
    return events


def test_the_odometry_has_caught_up_once_it_has_the_pose_of_the_last_lift_off_before_the_end():
    events = stance_events([0.2, 0.4, 0.6, 0.8])
    poses = [(0.2, 0.1, 0.0), (0.4, 0.3, 0.0)]
    assert not odometry_caught_up(events, poses, end=0.7)          # the stance ended at 0.6 is in flight
    assert odometry_caught_up(events, poses + [(0.6, 0.5, 0.0)], end=0.7)
    assert odometry_caught_up(events, poses, end=0.5)              # 0.6 and 0.8 are after the end
    assert odometry_caught_up(events[:1], [], end=0.7)             # no stance ended: nothing to wait for


def test_the_bridges_counters_cover_the_run_once_its_diagnostics_are_stamped_at_or_after_the_end():
    assert not bridge_caught_up({}, end=10.0)                       # none yet
    assert not bridge_caught_up({"time": "0.0000"}, end=10.0)       # the last one sent while disarmed
    assert not bridge_caught_up({"time": "9.9990"}, end=10.0)
    assert bridge_caught_up({"time": "10.0000"}, end=10.0)
    assert bridge_caught_up({"time": "14.5000"}, end=10.0)          # the lockstep bridge stepped on
    assert not bridge_caught_up({"time": "n/a"}, end=10.0)


@pytest.fixture(scope="module")
def step_run():
    """The MuJoCo robot commanded 1.0 m/s, stepped to 1.3 m/s at 6 s, 12 s after."""
    from lls_sim.mujoco_model.runner import RunConfig, run

    result = run(RunConfig(speed=1.0, duration=18.0, speed_steps=((6.0, 1.3),)))
    assert not result.failed, result.failure
    return result


def _ground_truth_speed(log, t0, t1):
    x0, x1 = np.interp((t0, t1), log["t"], log["x"])
    y0, y1 = np.interp((t0, t1), log["t"], log["y"])
    return math.hypot(x1 - x0, y1 - y0) / (t1 - t0)


def test_after_a_speed_step_the_speed_is_measured_from_10_strides_after_it(step_run):
    """The summary's mean speed is the ground truth's from the 21st touch-down after the step (10 strides)
    to the last lift-off, and the robot runs the new command there (the speed-step bar)."""
    log, events = step_run.log, step_run.events
    summary = summarise(events, log, 1.3, 1.0, 18.0, command_changed=6.0)
    tds = sorted(e.time for e in events if e.kind == EventKind.TOUCHDOWN and e.time > 6.0)
    last_lo = max(e.time for e in events if e.kind == EventKind.LIFTOFF)
    assert summary.measured_from == pytest.approx(tds[20], abs=2e-3)
    assert summary.mean_speed == pytest.approx(_ground_truth_speed(log, tds[20], last_lo), rel=5e-3)
    assert abs(summary.speed_error) < 0.02
    assert "after the speed step" in summary.text()


def test_without_the_step_time_the_speed_mixes_both_commands(step_run):
    summary = summarise(step_run.events, step_run.log, 1.3, 1.0, 18.0)
    assert summary.measured_from is None
    assert summary.mean_speed < 1.3 * 0.95 and "after the speed step" not in summary.text()


def test_a_turning_runs_summary_gives_the_yaw_rate_and_the_speed_along_the_circle():
    """A COM on a circle of radius 2 m at 1 m/s (0.5 rad/s) for 20 s: 1.6 turns, the chord says nothing."""
    import math

    from lls_control.contact_events import EventKind, LegEvent
    from lls_sim.run_summary import summarise

    t = np.arange(0.0, 20.0, 0.02)
    yaw = 0.5 * t
    log = {'t': t, 'x': 2.0 * np.sin(yaw), 'y': 2.0 * (1.0 - np.cos(yaw)),
           'yaw': (yaw + math.pi) % (2 * math.pi) - math.pi,          # as /ground_truth/odom gives it: wrapped
           'vx': np.cos(yaw), 'vy': np.sin(yaw), 'yaw_rate': np.full_like(t, 0.5)}
    events = []
    for n, t_td in enumerate(np.arange(0.1, 19.8, 0.165)):
        side = ("left", "right")[n % 2]
        events += [LegEvent(EventKind.TOUCHDOWN, side, float(t_td), 1.0, n),
                   LegEvent(EventKind.LIFTOFF, side, float(t_td + 0.16), 1.0, n)]
    summary = summarise(events, log, 1.0, 1.0, 20.0, commanded_yaw_rate=0.5, yaw_rate_changed=2.0)
    assert summary.mean_yaw_rate == pytest.approx(0.5, rel=1e-3) and summary.yaw_rate_source == 'ground truth'
    assert summary.mean_speed == pytest.approx(1.0, rel=1e-3)
    assert 'mean yaw rate' in summary.text() and 'after the command step' in summary.text()
    straight = summarise(events, log, 1.0, 1.0, 20.0)
    assert straight.mean_yaw_rate is None and 'mean yaw rate' not in straight.text()


def test_the_course_closure_puts_the_odometry_in_the_world_at_its_first_pose():
    """The world start (1, 2) at yaw 0.5; the robot ends 0.1 m from it by ground truth, and the odometry,
    rotated by -0.5 (its own frame), thinks it ends at its origin: 0.1 m off."""
    import math

    from lls_sim.run_summary import course_closure

    t = np.array([0.0, 1.0, 2.0])
    log = {'t': t, 'x': np.array([1.0, 3.0, 1.1]), 'y': np.array([2.0, 3.0, 2.0]), 'yaw': np.array([0.5, 2.0, 6.3])}
    odometry = [(0.0, 0.0, 0.0, 0.0), (1.0, 2.0, 1.0, 1.5), (2.0, 0.0, 0.0, 0.0)]
    closure = course_closure(log, odometry, 8.0)
    assert closure.closure == pytest.approx(0.1) and closure.odometry_error == pytest.approx(0.1)
    # an odometry that thinks it is 1 m ahead along its own x, i.e. along the world's 0.5 rad
    off = course_closure(log, odometry[:2] + [(2.0, 1.0, 0.0, 0.0)], 8.0)
    want = math.hypot(1.1 - (1.0 + math.cos(0.5)), 2.0 - (2.0 + math.sin(0.5)))
    assert off.odometry_error == pytest.approx(want) and '1.3 % of the 8.00 m path' in closure.text()


def test_without_ground_truth_the_yaw_rate_comes_from_the_odometrys_heading():
    """On the robot (no /ground_truth): the poses of /odom, one per stance, turning at 0.4 rad/s (wrapped)."""
    import math

    from lls_sim.run_summary import summarise

    poses = [(0.16 * k, 0.0, 0.0, (0.4 * 0.16 * k + math.pi) % (2 * math.pi) - math.pi) for k in range(200)]
    summary = summarise([], {}, 1.0, 1.0, 32.0, odometry=poses, commanded_yaw_rate=0.4)
    assert summary.yaw_rate_source == 'the leg odometry, /odom'
    assert summary.mean_yaw_rate == pytest.approx(0.4, rel=1e-9)


def test_on_the_robot_the_summary_prints_the_odometrys_speed_and_drift_and_no_nan():
    """No ground truth (the serial backend): 0.98 m/s along a course turning by 0.1 rad over the run."""
    import math

    from lls_control.contact_events import EventKind, LegEvent
    from lls_sim.run_summary import summarise

    poses, x, y = [], 0.0, 0.0
    for k in range(60):
        heading = 0.1 * k / 59
        x, y = x + 0.98 * 0.16 * math.cos(heading), y + 0.98 * 0.16 * math.sin(heading)
        poses.append((0.16 * (k + 1), x, y, heading))
    events = [LegEvent(kind, ("left", "right")[n % 2], 0.16 * n + dt, 1.0, n)
              for n in range(60) for kind, dt in ((EventKind.TOUCHDOWN, 0.0), (EventKind.LIFTOFF, 0.15))]
    summary = summarise(events, {}, 1.0, 1.0, 9.6, odometry=poses)
    text = summary.text()
    assert 'nan' not in text and 'no ground truth on the robot' in text and "the leg odometry's" in text
    assert summary.odometry_speed == pytest.approx(0.98, rel=1e-3)
    # after the 8 poses of the start left out, the first 4 stances' course is about 0.1 * 10/59, the last
    # 4's about 0.1 * 57/59
    assert summary.heading_drift == pytest.approx(0.1 * (57 - 10) / 59, rel=0.02)
