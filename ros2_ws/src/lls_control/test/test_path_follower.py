"""Pure pursuit on odometry poses: a unicycle (integrated here, the plant) follows a square and a figure
eight back to its start; a silent odometry and the path's end give the stop; bad paths are refused."""
import math

import numpy as np
import pytest

from lls_control.path_follower import (PathError, PathFollowerParams, PurePursuit, check_path,
                                       figure_eight_path, square_path)

STANCE = 0.16      # [s] one odometry pose per stance


def _drive(follower, start=(0.0, 0.0, 0.0), max_time=60.0, dt=0.01):
    """A unicycle at the commanded speed and yaw rate, the command updated at every pose (each stance)."""
    x, y, yaw = start
    t, track, cmd = 0.0, [(x, y)], None
    next_pose = 0.0
    while t < max_time:
        if t >= next_pose:
            follower.on_odometry(t, x, y, yaw)
            cmd = follower.command(t)
            next_pose += STANCE
            if cmd.done:
                return cmd, np.array(track), t
        x += cmd.speed * math.cos(yaw) * dt
        y += cmd.speed * math.sin(yaw) * dt
        yaw += cmd.yaw_rate * dt
        t += dt
        track.append((x, y))
    return cmd, np.array(track), t


def _distance_to_path(track, path):
    """Each track point's distance to the polyline (written out: segment by segment)."""
    out = []
    for p in track:
        d = math.inf
        for a, b in zip(path[:-1], path[1:]):
            ab = b - a
            f = min(max(np.dot(p - a, ab) / np.dot(ab, ab), 0.0), 1.0)
            d = min(d, float(np.linalg.norm(p - (a + f * ab))))
        out.append(d)
    return np.array(out)


def test_the_square_closes_at_its_start_and_the_track_stays_near_the_path():
    path = square_path(2.0)
    assert path.shape == (5, 2) and np.allclose(path[-1], path[0]) and np.allclose(path[2], [2.0, 2.0])
    follower = PurePursuit(path, PathFollowerParams(speed=0.8, lookahead=0.8, max_yaw_rate=0.75))
    cmd, track, t = _drive(follower)
    assert cmd.done and "reached the end" in cmd.reason
    assert np.linalg.norm(track[-1] - path[0]) < 0.15 + 0.8 * STANCE       # within the tolerance (+ one stance)
    assert 8.0 / 0.8 < t < 1.3 * 8.0 / 0.8                                   # about the path's length at speed
    assert _distance_to_path(track, path).max() < 0.6                         # corners cut by < 1 lookahead


def test_a_figure_eight_turns_both_ways_and_ends_at_the_start():
    path = figure_eight_path(1.5)
    follower = PurePursuit(path, PathFollowerParams(speed=0.8, lookahead=0.6, max_yaw_rate=0.75))
    assert follower.length == pytest.approx(2 * 2 * math.pi * 1.5, rel=0.01)
    cmd, track, _ = _drive(follower, max_time=120.0)
    assert cmd.done and np.linalg.norm(track[-1] - path[0]) < 0.3
    assert _distance_to_path(track, path).max() < 0.3


def test_a_silent_odometry_commands_the_stop_and_says_why():
    follower = PurePursuit(square_path(2.0), PathFollowerParams(odom_timeout=0.5, slowest_speed=0.6))
    assert follower.command(0.0).done and "no /odom yet" in follower.command(0.0).reason
    follower.on_odometry(1.0, 0.0, 0.0, 0.0)
    assert not follower.command(1.4).done
    cmd = follower.command(1.6)
    assert (cmd.speed, cmd.yaw_rate, cmd.done) == (0.6, 0.0, True) and "no /odom for 0.60 s" in cmd.reason
    follower.on_odometry(1.7, 0.1, 0.0, 0.0)
    assert not follower.command(1.7).done                  # the odometry is back: on again


def test_the_yaw_rate_is_pure_pursuits_curvature_times_speed_and_clamped():
    follower = PurePursuit([(0.0, 0.0), (10.0, 0.0)], PathFollowerParams(speed=1.0, lookahead=1.0, max_yaw_rate=5.0))
    follower.on_odometry(0.0, 0.0, -0.5, 0.0)              # 0.5 m right of the path, heading along it
    cmd = follower.command(0.0)
    goal = np.array([1.0, 0.0])                             # 1 m along the path from the projection (0, 0)
    alpha, distance = math.atan2(0.5, goal[0]), math.hypot(1.0, 0.5)
    assert cmd.yaw_rate == pytest.approx(1.0 * 2.0 * math.sin(alpha) / distance)
    slow = PurePursuit([(0.0, 0.0), (10.0, 0.0)], PathFollowerParams(speed=1.0, lookahead=1.0, max_yaw_rate=0.3))
    slow.on_odometry(0.0, 0.0, -0.5, 0.0)
    assert slow.command(0.0).yaw_rate == pytest.approx(0.3)


@pytest.mark.parametrize("points, match", [([(0.0, 0.0)], "at least two"), ([(0, 0), (1, math.nan)], "point 1"),
                                           ([(1, 1), (1, 1)], "zero length"), (["a", "b"], "pairs")])
def test_bad_paths_are_refused_by_name(points, match):
    with pytest.raises(PathError, match=match):
        check_path(points)


def test_the_end_is_the_closest_approach_to_the_last_point():
    """Poses 0.3 m apart along a line past the end at 1.0 m: the closest is (0.9, 0.05), then it grows."""
    follower = PurePursuit([(0.0, 0.0), (1.0, 0.0)], PathFollowerParams(lookahead=0.5, goal_tolerance=0.01))
    for k, x in enumerate((0.0, 0.3, 0.6, 0.9, 1.2)):
        follower.on_odometry(0.1 * k, x, 0.05, 0.0)
        cmd = follower.command(0.1 * k)
    assert cmd.done and follower.end_pose == (0.30000000000000004, 0.9, 0.05, 0.0)
    assert "0.112 m from its last point" in cmd.reason
