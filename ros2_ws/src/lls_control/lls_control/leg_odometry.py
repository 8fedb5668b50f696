"""Leg odometry: the body's motion over each stance from the hip and crank encoders and the switches.

What the robot measures (paper V-D): each leg's hip and crank angles, its
contact switch and, optionally, a yaw-rate gyro. In stance the foot is pinned
(the claws hold the ground), so the body moves about a fixed point:

    foot = p + R(yaw) r(q, alpha),      r = hip + L(alpha) (cos q, sin q)      (body frame, REP-103)

with q the hip joint angle, alpha the crank angle and L the leg length. The
spring's compression is not measured, so L is known only where the leg force
is zero: at touch-down and at lift-off, where the leg is at the crank-slider's
rest length (eq. 1 with the finite rod, :func:`leg_rest_length`). Over the
stance n, in the body frame at its touch-down,

    delta_p = r_TD - R(delta_yaw) r_LO,        speed_n = |delta_p| / (t_LO - t_TD)

The next foot lands as this one lifts off (the LLS has no flight phase), so
the stances tile the run and their displacements sum to the path.

What it cannot observe
----------------------
* **delta_yaw** without a gyro. The body turns by about 0.05 rad in a stance,
  which enters delta_p through the 0.14 m leg: taking it as zero makes the
  speed 5-8 % low (docs/odometry.md). Without a gyro a model of the steady
  gait's turn at the measured touch-down angle is used instead
  (``nominal_turn``): the MuJoCo robot's, measured with its gyro
  (:func:`measured_stance_turn`), or the rigid-body gait table's
  (:func:`rigid_body_turn`). It holds near the steady gait, not in a transient.
* **Heading** without a gyro: nothing measures the body's yaw in the world.
  The pose's yaw is then the sum of the nominal swings (zero over a stride),
  i.e. a guess, and /odom says so in its covariance.
* **Position** is dead reckoning: its error grows with the distance run.

A stance whose events do not pair up (a missed switch: a lift-off without
its touch-down, or a touch-down before the last stance ended) gives no
estimate and is counted in :attr:`LegOdometry.missed`, with the reason in
:attr:`LegOdometry.last_problem`: a wrong speed is never reported.
"""
from __future__ import annotations

import functools
import math
from dataclasses import dataclass
from typing import Callable, Optional

import numpy as np

from lls_control.contact_events import EventKind, LegEvent
from lls_control.conventions import hip_angle_to_leg_angle, other_side
from lls_control.csv_tables import packaged, read_rows, write_rows
from lls_description.leg_geometry import LegGeometry


def leg_rest_length(geometry: LegGeometry, crank_angle: float) -> float:
    """Hip-to-foot length of the unloaded leg at ``crank_angle`` [rad]: eq. (1) with the finite rod.

    l = l0 + r cos(alpha) + sqrt(L^2 - r^2 sin^2 alpha) - sqrt(L^2 - r^2), the crank-slider of
    docs/mujoco_model.md (lls_sim.mujoco_model.crank_slider is the model's copy, tested equal).
    """
    r, rod = geometry.crank_length, geometry.rod_length
    s = math.sin(crank_angle)
    return (geometry.rest_length + r * math.cos(crank_angle)
            + math.sqrt(rod * rod - r * r * s * s) - math.sqrt(rod * rod - r * r))


def hip_to_foot(geometry: LegGeometry, side: str, hip_angle: float, crank_angle: float) -> tuple:
    """(x, y) [m] of the unloaded foot of ``side`` from the body origin, body frame (REP-103)."""
    length = leg_rest_length(geometry, crank_angle)
    lateral = geometry.hip_lateral if side == "left" else -geometry.hip_lateral
    return (geometry.hip_fore_aft + length * math.cos(hip_angle),
            lateral + length * math.sin(hip_angle))


def stance_displacement(geometry: LegGeometry, touchdown: LegEvent, liftoff: LegEvent,
                        yaw_change: float) -> tuple:
    """The body's displacement (dx, dy) [m] over a stance, in the body frame at its touch-down."""
    x0, y0 = hip_to_foot(geometry, touchdown.side, touchdown.hip_angle, touchdown.crank_angle)
    x1, y1 = hip_to_foot(geometry, liftoff.side, liftoff.hip_angle, liftoff.crank_angle)
    c, s = math.cos(yaw_change), math.sin(yaw_change)
    return x0 - (c * x1 - s * y1), y0 - (s * x1 + c * y1)


STANCE_TURN_COLUMNS = ("beta_td", "turn")


@functools.lru_cache(maxsize=1)
def measured_stance_turn() -> tuple:
    """The MuJoCo robot's turn per stance [rad] (magnitude; left stances turn left) against its touch-down
    angle beta^TD [rad], measured with its gyro over 0.6-1.4 m/s: ``lls_control/data/stance_turn.csv``,
    with the command that remakes it (docs/odometry.md). The rigid-body model's (-2 theta of the gait
    table) is 0.86-1.77 times smaller at the same angle."""
    with packaged("stance_turn.csv") as path:
        return tuple((b, t) for b, t in read_rows(path, STANCE_TURN_COLUMNS, "stance turn table"))


def write_stance_turn(path, points, comment: str) -> None:
    """((beta^TD, turn), ...) as the stance turn table, after ``comment`` (its '#' lines)."""
    write_rows(path, STANCE_TURN_COLUMNS, [(f"{b:.3f}", f"{t:.4f}") for b, t in points], comment)


def turn_model(points) -> Callable[[float], float]:
    """beta^TD [rad] -> the turn per stance [rad] of ((beta, turn), ...) points (interpolated, held beyond)."""
    betas = [float(b) for b, _ in points]
    turns = [float(t) for _, t in points]
    if len(betas) < 1 or any(b1 <= b0 for b0, b1 in zip(betas, betas[1:])):
        raise ValueError(f"a turn model needs (beta, turn) points by increasing beta, got {points!r}")

    return lambda beta_td: float(np.interp(beta_td, betas, turns))


def rigid_body_turn(table) -> Callable[[float], float]:
    """The rigid-body model's turn per stance at beta^TD, from a GaitTable (-2 theta at a left touch-down)."""
    return lambda beta_td: abs(nominal_yaw_change("left", table.theta_at_beta(beta_td)))


def nominal_yaw_change(side: str, theta_td: float) -> float:
    """The body's turn over a stance of the periodic gait [rad]: from theta_td to its mirror -theta_td.

    ``theta_td`` is the gait table's yaw at a left touch-down (lls_control.gait_table.GaitPoint);
    the right stance is the mirror image.
    """
    return -2.0 * theta_td if side == "left" else 2.0 * theta_td


@dataclass(frozen=True)
class StanceOdometry:
    """One stance's estimate: times [s], displacement (dx, dy) [m] in the body frame at touch-down,
    the body's turn [rad] (from the gyro, or the nominal one), the pose after it (x, y [m], yaw
    [rad], odom frame) and the mean speed [m/s]."""

    step_index: int
    side: str
    t_td: float
    t_lo: float
    dx: float
    dy: float
    yaw_change: float
    gyro: bool
    x: float
    y: float
    yaw: float

    @property
    def duration(self) -> float:
        return self.t_lo - self.t_td

    @property
    def distance(self) -> float:
        return math.hypot(self.dx, self.dy)

    @property
    def speed(self) -> float:
        return self.distance / self.duration

    @property
    def body_velocity(self) -> tuple:
        """The stance's mean velocity (vx, vy) [m/s] in the body frame at lift-off (REP-103)."""
        c, s = math.cos(self.yaw_change), math.sin(self.yaw_change)
        vx, vy = self.dx / self.duration, self.dy / self.duration
        return c * vx + s * vy, -s * vx + c * vy


class LegOdometry:
    """Contact events (with their crank angles and the gyro's yaw) in, one StanceOdometry per stance out.

    The pose starts at (0, 0, 0) in the odom frame (REP-105: the body frame at the first stance).
    ``nominal_turn(beta_td)``: the steady gait's turn per stance [rad] at a touch-down angle (e.g.
    ``turn_model(measured_stance_turn())``), for the body's turn when the events carry no gyro yaw (a
    left stance turns left); None: no turn is assumed (5-8 % low on the MuJoCo robot).
    """

    def __init__(self, geometry: Optional[LegGeometry] = None,
                 nominal_turn: Optional[Callable[[float], float]] = None):
        self.geometry = geometry or LegGeometry.of_robot()
        self.nominal_turn = nominal_turn
        self.x = self.y = self.yaw = 0.0
        self._touchdown: dict = {}
        self._gyro_offset: Optional[float] = None
        self._started = False
        self.last: Optional[StanceOdometry] = None
        self.stances = 0
        self.missed = 0
        self.last_problem = ""

    @classmethod
    def of_robot(cls, geometry: Optional[LegGeometry] = None) -> "LegOdometry":
        """The robot's odometry: its leg geometry (lls_description) and its turn per stance measured with the
        gyro (:func:`measured_stance_turn`). Every host's (the planner's, the leg_odometry node's) is this
        one, so their estimates agree."""
        return cls(geometry, turn_model(measured_stance_turn()))

    def _problem(self, text: str) -> None:
        self.missed += 1
        self.last_problem = text

    def on_event(self, event: LegEvent) -> Optional[StanceOdometry]:
        """Feed one event; at a lift-off that closes a stance, that stance's estimate."""
        if event.crank_angle is None:
            raise ValueError(f"leg odometry needs the crank angle at each contact event; {event} has none")
        if event.kind == EventKind.TOUCHDOWN:
            self._started = True
            open_stance = self._touchdown.pop(other_side(event.side), None)
            if open_stance is not None and open_stance.step_index == event.step_index - 1:
                self._problem(f"missed lift-off of the {open_stance.side} leg (stance {open_stance.step_index})")
            self._touchdown[event.side] = event
            return None
        touchdown = self._touchdown.pop(event.side, None)
        if touchdown is None and not self._started:
            self._started = True        # the stance under way when the host started: no touch-down seen
            return None
        if touchdown is None or touchdown.step_index != event.step_index:
            self._problem(f"lift-off of the {event.side} leg (stance {event.step_index}) without its touch-down")
            return None
        if not event.time > touchdown.time:
            self._problem(f"stance {event.step_index} of the {event.side} leg has no duration")
            return None
        return self._close(touchdown, event)

    def _close(self, touchdown: LegEvent, liftoff: LegEvent) -> StanceOdometry:
        gyro = touchdown.yaw is not None and liftoff.yaw is not None
        if gyro:
            if self._gyro_offset is None:
                self._gyro_offset = self.yaw - touchdown.yaw
            yaw_td = touchdown.yaw + self._gyro_offset
            turn = liftoff.yaw - touchdown.yaw
        else:
            yaw_td = self.yaw
            turn = 0.0
            if self.nominal_turn is not None:
                turn = self.nominal_turn(hip_angle_to_leg_angle(touchdown.hip_angle, touchdown.side, "td"))
                turn = turn if liftoff.side == "left" else -turn
        dx, dy = stance_displacement(self.geometry, touchdown, liftoff, turn)
        c, s = math.cos(yaw_td), math.sin(yaw_td)
        self.x += c * dx - s * dy
        self.y += s * dx + c * dy
        self.yaw = yaw_td + turn
        self.stances += 1
        self.last = StanceOdometry(liftoff.step_index, liftoff.side, touchdown.time, liftoff.time, dx, dy,
                                   turn, gyro, self.x, self.y, self.yaw)
        return self.last
