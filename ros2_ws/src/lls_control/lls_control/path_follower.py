"""Pure pursuit of a waypoint path on the robot's own odometry: the speed and yaw-rate commands.

The path is a polyline of waypoints (x, y) [m] in the odometry's frame
(REP-105 ``odom``). At each odometry pose (x, y, heading) the follower
projects the robot onto the path (never backwards along it), takes the goal
point ``lookahead`` metres further along the path, and commands the yaw rate
of the circle through the robot and the goal point, tangent to the heading
(pure pursuit, Coulter 1992):

    yaw rate = speed * 2 sin(alpha) / L,

alpha the goal's bearing from the heading, L the distance to it, clamped to
``max_yaw_rate``. The speed is ``speed`` throughout. The run ends at the
robot's closest approach to the path's last point, once its projection is
within a lookahead of the end: where the distance to that point is within
``goal_tolerance``, or grows again (the robot is past it): then, and whenever the odometry has been silent
for ``odom_timeout``, the command is the stop the robot can make, zero yaw
rate at ``slowest_speed`` (a running robot does not stand still), with the
reason. The heading is the odometry's yaw averaged over the last two poses
(one per stance, which cancels the stride's own yaw swing). Time is passed in.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Optional, Sequence

import numpy as np


class PathError(ValueError):
    """A path the follower refuses (what is wrong is in the message)."""


@dataclass(frozen=True)
class PathFollowerParams:
    """speed [m/s], lookahead [m], goal_tolerance [m], max_yaw_rate [rad/s], odom_timeout [s],
    slowest_speed [m/s] (the stop command)."""

    speed: float = 0.8
    lookahead: float = 0.8
    goal_tolerance: float = 0.05
    max_yaw_rate: float = 0.75
    odom_timeout: float = 0.5
    slowest_speed: float = 0.6

    def __post_init__(self) -> None:
        for name in ("speed", "lookahead", "goal_tolerance", "max_yaw_rate", "odom_timeout", "slowest_speed"):
            value = getattr(self, name)
            if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0.0):
                raise ValueError(f"PathFollowerParams.{name} must be a finite number > 0, got {value!r}")


@dataclass(frozen=True)
class FollowerCommand:
    """What to publish on /cmd_vel: speed [m/s], yaw rate [rad/s]; ``done`` with the reason at the end."""

    speed: float
    yaw_rate: float
    done: bool = False
    reason: str = ""


def check_path(points: Sequence[Sequence[float]]) -> np.ndarray:
    """The waypoints as an N x 2 array; PathError naming what is wrong (fewer than two points, a
    non-finite coordinate, a zero-length path)."""
    try:
        path = np.asarray(points, dtype=float).reshape(-1, 2)
    except (TypeError, ValueError):
        raise PathError(f"the path must be (x, y) pairs, got {points!r}") from None
    if len(path) < 2:
        raise PathError(f"the path needs at least two points, got {len(path)}")
    bad = np.flatnonzero(~np.isfinite(path).all(axis=1))
    if len(bad):
        raise PathError(f"the path's point {int(bad[0])} is not finite: {path[bad[0]].tolist()}")
    if not np.any(np.hypot(*np.diff(path, axis=0).T) > 0.0):
        raise PathError("the path has zero length (all its points are the same)")
    return path


def square_path(side: float, start: Sequence[float] = (0.0, 0.0), heading: float = 0.0,
                left: bool = True) -> np.ndarray:
    """A closed square of ``side`` [m] from ``start`` along ``heading`` [rad], turning left (or right)."""
    turn = 1.0 if left else -1.0
    corners = [np.asarray(start, float)]
    for k in range(4):
        a = heading + turn * k * math.pi / 2.0
        corners.append(corners[-1] + side * np.array([math.cos(a), math.sin(a)]))
    return np.array(corners)


def figure_eight_path(radius: float, start: Sequence[float] = (0.0, 0.0), heading: float = 0.0,
                      points_per_circle: int = 24) -> np.ndarray:
    """Two circles of ``radius`` [m] touching at ``start``, the left one first, back to the start."""
    x0, y0 = start
    out = []
    for turn in (1.0, -1.0):
        centre = np.array([x0 - turn * radius * math.sin(heading), y0 + turn * radius * math.cos(heading)])
        phase0 = math.atan2(y0 - centre[1], x0 - centre[0])
        for k in range(points_per_circle + 1):
            a = phase0 + turn * 2.0 * math.pi * k / points_per_circle
            out.append(centre + radius * np.array([math.cos(a), math.sin(a)]))
    return np.array(out)


class PurePursuit:
    """The follower of one path (see the module docstring)."""

    def __init__(self, path: Sequence[Sequence[float]], params: PathFollowerParams = PathFollowerParams()):
        self.path = check_path(path)
        self.params = params
        seg = np.diff(self.path, axis=0)
        self._length = np.hypot(seg[:, 0], seg[:, 1])
        self._cumulative = np.concatenate([[0.0], np.cumsum(self._length)])
        self.progress = 0.0                       # arc length of the robot's projection [m]
        self.done: Optional[str] = None
        self._poses: list = []                    # the last two (time, x, y, yaw)
        self._end_distance = math.inf             # the closest the robot came to the last point [m]
        #: the pose (time, x, y, yaw) the run ended at: the closest approach to the last point
        self.end_pose: Optional[tuple] = None

    @property
    def length(self) -> float:
        """The path's length [m]."""
        return float(self._cumulative[-1])

    def point_at(self, s: float) -> np.ndarray:
        """The path's point at arc length ``s`` [m] (clipped to the path)."""
        s = min(max(float(s), 0.0), self.length)
        i = int(min(np.searchsorted(self._cumulative, s, side="right") - 1, len(self._length) - 1))
        while self._length[i] == 0.0 and i > 0:
            i -= 1
        f = (s - self._cumulative[i]) / self._length[i] if self._length[i] > 0.0 else 0.0
        return self.path[i] + f * (self.path[i + 1] - self.path[i])

    def _project(self, xy: np.ndarray) -> float:
        """Arc length of the path's nearest point to ``xy`` at or after the progress, within 2 lookaheads."""
        best_s, best_d = self.progress, math.inf
        window = self.progress + 2.0 * self.params.lookahead
        for i, length in enumerate(self._length):
            if length == 0.0 or self._cumulative[i] > window or self._cumulative[i + 1] < self.progress:
                continue
            a, d = self.path[i], (self.path[i + 1] - self.path[i]) / length
            s = self._cumulative[i] + min(max(float(np.dot(xy - a, d)), 0.0), length)
            s = min(max(s, self.progress), window)
            dist = float(np.linalg.norm(self.point_at(s) - xy))
            if dist < best_d:
                best_s, best_d = s, dist
        return best_s

    def on_odometry(self, time: float, x: float, y: float, yaw: float) -> None:
        """A pose of the odometry (one per stance) at ``time`` [s]."""
        self._poses = (self._poses + [(float(time), float(x), float(y), float(yaw))])[-2:]

    def heading(self) -> float:
        """The mean yaw of the last two poses [rad] (their difference wrapped)."""
        if len(self._poses) == 1:
            return self._poses[0][3]
        a, b = self._poses[0][3], self._poses[1][3]
        return a + 0.5 * ((b - a + math.pi) % (2.0 * math.pi) - math.pi)

    def command(self, time: float) -> FollowerCommand:
        """The command at ``time`` [s] from the latest pose."""
        p = self.params
        stop = FollowerCommand(p.slowest_speed, 0.0, True)
        if self.done is not None:
            return FollowerCommand(stop.speed, 0.0, True, self.done)
        if not self._poses or time - self._poses[-1][0] > p.odom_timeout:
            why = "no /odom yet" if not self._poses else f"no /odom for {time - self._poses[-1][0]:.2f} s"
            return FollowerCommand(stop.speed, 0.0, True, f"{why} (timeout {p.odom_timeout:g} s): stopping")
        _, x, y, _ = self._poses[-1]
        xy = np.array([x, y])
        self.progress = self._project(xy)
        if self.length - self.progress < p.lookahead:
            distance = float(np.linalg.norm(xy - self.path[-1]))
            if distance <= p.goal_tolerance or distance > self._end_distance:
                closest = self._poses[-1] if distance <= self._end_distance else self._poses[0]
                self.done = (f"reached the end of the {self.length:.2f} m path "
                             f"({min(distance, self._end_distance):.3f} m from its last point)")
                self.end_pose = closest
                return FollowerCommand(stop.speed, 0.0, True, self.done)
            self._end_distance = distance
        goal = self.point_at(self.progress + p.lookahead)
        if self.length - self.progress < p.lookahead:          # near the end: aim past the last point
            end_dir = self.path[-1] - self.path[-2]
            goal = self.path[-1] + end_dir / np.linalg.norm(end_dir) * (p.lookahead - (self.length - self.progress))
        dx, dy = goal - xy
        distance = math.hypot(dx, dy)
        alpha = math.atan2(dy, dx) - self.heading()
        alpha = (alpha + math.pi) % (2.0 * math.pi) - math.pi
        rate = p.speed * 2.0 * math.sin(alpha) / max(distance, 1e-6)
        return FollowerCommand(p.speed, min(max(rate, -p.max_yaw_rate), p.max_yaw_rate))
