"""The climb's stride feedback: both inputs of each stance from the robot's measured state (docs/slopes.md).

Up a steep slope (10 deg and more) the robot runs the climbing design: a
30 mm crank (eq. 1's l_dev), a lateral bounce delta = 0.4 rad, and the stance
hip's yaw hold on the board (:mod:`lls_control.stance_yaw_hold`). Its step
map, identified on the robot (lls_sim.mujoco_model.climb_identification),
is unstable (a complex pair of modulus 1.17 in (v, delta) at 10 deg), and
eq. (2)'s leg-angle law does not hold it. This feedback does:

* the state at stance n's touch-down is x_n = (v, delta, theta, theta_dot)
  (the paper frame of that stance: speed, heading of the velocity in the
  body, yaw from the course, yaw rate), with its periodic value x*;
* the inputs of stance n are u_n = (beta^TD, omega): the touch-down angle
  (eq. 2's output) and eq. (1)'s crank rate, with their periodic value u*;
* the host plans stance n+1 at stance n's touch-down, so
  u_{n+1} = u* - K [x_n - x*; u_n - u*], K the LQR gain of the step map
  with that one-stance delay;
* x_n is estimated from what the robot measures, by a linear observer W:
  x_n = W^T m_n, m_n = (speed, direction of the velocity in the body, turn
  and duration of stance n-1 from the leg odometry; theta at the
  touch-down from the gyro; u_{n-1}; 1).

The numbers (x*, u*, K, W, the yaw hold's gains and reference) come from
the identification, one set per incline, in the package's
``data/climb_feedback.json``.
"""
from __future__ import annotations

import json
import math
from dataclasses import asdict, dataclass, field, replace
from pathlib import Path
from typing import Optional, Sequence

import numpy as np

from lls_control.conventions import side_sign
from lls_control.csv_tables import packaged
from lls_control.gait_table import GaitPoint
from lls_control.leg_odometry import StanceOdometry
from lls_control.stance_yaw_hold import StanceYawReference, YawHoldGains

#: The observer's measurement vector m_n, in order.
MEASUREMENTS = ("speed", "direction", "turn", "duration", "theta", "beta_prev", "omega_prev", "one")
STATE = ("v", "delta", "theta", "theta_dot")
INPUTS = ("beta_td", "omega")
FILE_NAME = "climb_feedback.json"


@dataclass(frozen=True)
class ClimbFeedback:
    """One incline's stride feedback (see the module docstring).

    incline [rad] and crank_length [m]: the slope and the design it was identified for; x_star (4),
    u_star (2): the periodic touch-down state and inputs; gain: K, 2 x 6; observer: W, 8 x 4 (rows in
    :data:`MEASUREMENTS` order); yaw_hold, reference: the stance hip's yaw hold it was identified with;
    beta_lo [rad], crank_phase_td [rad]: the gait's lift-off angle and eq. (1)'s phase; beta_range,
    omega_range: the clip of the inputs.
    """

    incline: float
    crank_length: float
    x_star: tuple
    u_star: tuple
    gain: tuple
    observer: tuple
    yaw_hold: YawHoldGains
    reference: StanceYawReference
    beta_lo: float
    crank_phase_td: float = 0.0
    beta_range: tuple = (0.6, 1.45)
    omega_range: tuple = (10.0, 45.0)
    notes: dict = field(default_factory=dict, compare=False)

    def __post_init__(self) -> None:
        shapes = {"x_star": (4,), "u_star": (2,), "gain": (2, 6), "observer": (len(MEASUREMENTS), 4),
                  "beta_range": (2,), "omega_range": (2,)}
        for name, shape in shapes.items():
            value = np.asarray(getattr(self, name), dtype=float)
            if value.shape != shape or not np.all(np.isfinite(value)):
                raise ValueError(f"ClimbFeedback.{name} must be finite numbers of shape {shape}, got "
                                 f"{getattr(self, name)!r}")
        if not -math.pi / 2 <= self.incline <= math.pi / 2:
            raise ValueError(f"ClimbFeedback.incline must be in [-pi/2, pi/2] rad, got {self.incline!r}")
        if not self.crank_length > 0.0:
            raise ValueError(f"ClimbFeedback.crank_length must be > 0 m, got {self.crank_length!r}")
        for lo, hi, name in (self.beta_range + ("beta_range",), self.omega_range + ("omega_range",)):
            if not lo < hi:
                raise ValueError(f"ClimbFeedback.{name} must be (low, high) with low < high, got ({lo}, {hi})")

    # ------------------------------------------------------------------ the law
    def inputs(self, x: Sequence[float], u_now: Sequence[float]) -> tuple[float, float]:
        """(beta^TD, omega) of the next stance from stance n's state ``x`` and inputs ``u_now``, clipped."""
        z = np.concatenate([np.asarray(x, float) - self.x_star, np.asarray(u_now, float) - self.u_star])
        u = np.asarray(self.u_star) - np.asarray(self.gain) @ z
        return (float(np.clip(u[0], *self.beta_range)), float(np.clip(u[1], *self.omega_range)))

    def estimate(self, m: Sequence[float]) -> np.ndarray:
        """x_n from the measurement vector m_n (:data:`MEASUREMENTS`)."""
        return np.asarray(m, float) @ np.asarray(self.observer)

    def gait(self) -> GaitPoint:
        """The periodic gait it holds, as the planner's gait point (the rigid-body model's stance time)."""
        v, delta, theta, theta_dot = self.x_star
        return GaitPoint(v, self.u_star[0], self.beta_lo, self.u_star[1], self.crank_phase_td,
                         self.reference.stance_time, delta, theta, theta_dot, float("nan"))

    def held(self, u: Optional[Sequence[float]] = None, x: Optional[Sequence[float]] = None) -> "ClimbFeedback":
        """The same with K = 0: every stance runs ``u`` (default u*), and the gait (the run's start) is at
        touch-down state ``x`` (default x*). For the identification."""
        u = self.u_star if u is None else tuple(float(v) for v in u)
        x = self.x_star if x is None else tuple(float(v) for v in x)
        return replace(self, x_star=x, u_star=u, gain=((0.0,) * 6,) * 2,
                       beta_range=(min(self.beta_range[0], u[0]), max(self.beta_range[1], u[0])),
                       omega_range=(min(self.omega_range[0], u[1]), max(self.omega_range[1], u[1])))

    # ------------------------------------------------------------------ file
    def to_dict(self) -> dict:
        d = asdict(self)
        for name in ("x_star", "u_star", "beta_range", "omega_range"):
            d[name] = [float(v) for v in d[name]]
        d["gain"] = [[float(v) for v in row] for row in self.gain]
        d["observer"] = [[float(v) for v in row] for row in self.observer]
        return d

    @classmethod
    def from_dict(cls, d: dict, where: str = "climb feedback") -> "ClimbFeedback":
        try:
            return cls(float(d["incline"]), float(d["crank_length"]), tuple(d["x_star"]), tuple(d["u_star"]),
                       tuple(tuple(r) for r in d["gain"]), tuple(tuple(r) for r in d["observer"]),
                       YawHoldGains(**d["yaw_hold"]), StanceYawReference(**d["reference"]), float(d["beta_lo"]),
                       float(d.get("crank_phase_td", cls.crank_phase_td)),
                       tuple(d.get("beta_range", cls.beta_range)), tuple(d.get("omega_range", cls.omega_range)),
                       dict(d.get("notes", {})))
        except (KeyError, TypeError) as exc:
            raise ValueError(f"{where}: not a climb feedback entry ({type(exc).__name__}: {exc})") from None


def write_feedbacks(path, feedbacks: Sequence[ClimbFeedback]) -> None:
    """Write ``feedbacks`` as the JSON list :func:`read_feedbacks` reads."""
    Path(path).write_text(json.dumps([f.to_dict() for f in feedbacks], indent=1) + "\n")


def read_feedbacks(path=None) -> list[ClimbFeedback]:
    """The feedbacks in ``path`` (default: the package's ``data/climb_feedback.json``); ValueError naming the
    file for a bad one."""
    if path is None:
        with packaged(FILE_NAME) as shipped:
            return read_feedbacks(shipped)
    path = Path(path)
    try:
        entries = json.loads(path.read_text())
    except json.JSONDecodeError as exc:
        raise ValueError(f"{path}: not JSON ({exc})") from None
    if not isinstance(entries, list):
        raise ValueError(f"{path}: expected a list of climb feedback entries")
    return [ClimbFeedback.from_dict(e, f"{path}[{i}]") for i, e in enumerate(entries)]


def feedback_for(incline: float, crank_length: float, feedbacks: Sequence[ClimbFeedback],
                 tolerance: float = math.radians(0.05)) -> ClimbFeedback:
    """The entry identified for ``incline`` [rad] and ``crank_length`` [m]; ValueError naming what there is."""
    for f in feedbacks:
        if abs(f.incline - incline) <= tolerance and abs(f.crank_length - crank_length) < 1e-6:
            return f
    have = ", ".join(f"{math.degrees(f.incline):g} deg / {f.crank_length * 1e3:g} mm" for f in feedbacks)
    raise ValueError(f"no climb feedback for {math.degrees(incline):g} deg with a {crank_length * 1e3:g} mm crank "
                     f"(identified: {have or 'none'}; lls_sim_run identify-climb makes one)")


def load_feedback(source: str, incline: float, crank_length: float) -> ClimbFeedback:
    """The feedback for ``incline`` [rad] and ``crank_length`` [m] from ``source``: ``packaged`` (the
    package's file) or a JSON file's path (what the nodes' ``climb_feedback`` parameter names); OSError
    or ValueError saying what is wrong."""
    return feedback_for(incline, crank_length, read_feedbacks(None if source == "packaged" else source))


def measurement(stance: StanceOdometry, touchdown_yaw: float, touchdown_side: str, course: float,
                u_prev: Sequence[float]) -> np.ndarray:
    """m_n (:data:`MEASUREMENTS`): stance n-1's odometry in its own mirrored paper frame, theta at stance
    n's touch-down (the gyro's yaw from the course), and stance n-1's inputs."""
    s_prev = side_sign(stance.side)
    vx, vy = stance.body_velocity
    theta = side_sign(touchdown_side) * (touchdown_yaw - course)
    return np.array([stance.speed, s_prev * math.atan2(vy, vx), s_prev * stance.yaw_change, stance.duration,
                     theta, float(u_prev[0]), float(u_prev[1]), 1.0])


class ClimbController:
    """The feedback in a run: the course, the last stance's odometry and the inputs planned so far.

    ``start_side``: the run starts in that leg's stance on the feedback's gait, with the gyro's zero there
    (as the sim bridge and the board start), so the course's yaw in the gyro's frame is -s theta*; None:
    the course is taken at the first touch-down with a yaw, from the gait's theta there."""

    def __init__(self, feedback: ClimbFeedback, start_side: Optional[str] = "left"):
        self.feedback = feedback
        #: The course's yaw in the gyro's frame (None until known).
        self.course: Optional[float] = (None if start_side is None
                                        else -side_sign(start_side) * feedback.x_star[2])
        self._stance: Optional[StanceOdometry] = None
        # inputs of the stance under way (u_n) and of the one before (u_{n-1}): the initial plans run u*
        self._u_now = tuple(feedback.u_star)
        self._u_prev = tuple(feedback.u_star)
        self.estimates = 0

    def on_stance(self, stance: Optional[StanceOdometry]) -> None:
        """A stance's odometry (at its lift-off; None if it gave none)."""
        self._stance = stance

    def on_touchdown(self, side: str, yaw: Optional[float]) -> tuple[float, float]:
        """Stance n began on ``side`` (gyro yaw ``yaw`` [rad], None without a gyro): the next stance's
        (beta^TD, omega). Without a measurement (the first stances, no gyro) it is u*."""
        f = self.feedback
        have_yaw = yaw is not None and math.isfinite(yaw)
        if self.course is None and have_yaw:
            self.course = yaw - side_sign(side) * f.x_star[2]
        if have_yaw and self._stance is not None and self._stance.side != side:
            x = f.estimate(measurement(self._stance, yaw, side, self.course, self._u_prev))
            u_next = f.inputs(x, self._u_now)
            self.estimates += 1
        else:
            u_next = tuple(f.u_star)
        self._u_prev, self._u_now = self._u_now, u_next
        self._stance = None
        return u_next
