"""Steady turns of the rigid-body LLS on level ground, by the stride map.

The LLS has no preferred heading: a gait rotated about +z is a gait (the
heading eigenvalue +1, :mod:`.stability`). So a stride whose touch-down
state returns with only its yaw advanced is a *steady turn*: periodic in
the body frame, with a fixed yaw change ``dtheta`` per stride. The legs turn
the runner by the asymmetry of their touch-down angles, as the planner's
heading hold steers (lls_control.heading_hold): the left leg lands at
``beta_td + steer``, the right at ``beta_td - steer``. With the stride map
of :mod:`.traverse` (a left stance, then a right one, paper frame W,
unmirrored),

    z_{n+2} = R( L(z_n, beta_td + steer), beta_td - steer ) = z_n + (0, 0, dtheta, 0),
    z = (v, delta, theta, theta_dot) at a left touch-down,

and at a fixed touch-down angle beta_td and speed v (the planner's gaits
are for a speed) Newton shooting solves the four unknowns
``(delta, theta_dot, omega, steer)`` from those four conditions; theta is
any (set to 0: the rotation). The yaw rate is dtheta over the stride's
period, the radius that of the circle the touch-downs lie on. A positive dtheta is a left
(counter-clockwise) turn in the paper frame as in REP-103, and needs a
negative steer: the larger right touch-down angle.

What must hold, and is tested: dtheta = 0 is the straight periodic gait;
a right turn is the mirror image of the left one (its left touch-down state
is the mirror of the left turn's right touch-down state); the crank's work
over a turning stride pays the damper alone (level ground); the radius is
about speed / yaw rate.

:func:`turning_branch` continues the turns in dtheta from the straight gait
until Newton fails or a stance does: the tightest turn at that speed, and
the reason the branch ends there.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Optional, Sequence

import numpy as np

from lls_control.conventions import check_leg_angle

from .periodic_gait import NoPeriodicGait, newton_shooting
from .return_map import ReturnMap, StanceFailure
from .stability import eigenvalues_with_heading
from .traverse import stride, stride_jacobian

#: scale of the Newton unknowns (delta, theta_dot, omega, steer) for the finite differences
_SCALE = np.array([1.0, 10.0, 20.0, 1.0])
#: the straight gait's neighbourhood (Fig. 7), the first guess of a branch
DEFAULT_GUESS = (0.16, -0.9, 23.0, 0.0)


@dataclass(frozen=True)
class TurningGait:
    """A steady turn: the left touch-down state (theta = 0), the legs' touch-down angles
    ``beta_td +- steer`` [rad], the crank rate omega [rad/s], the yaw change per stride, the stride."""

    v: float
    delta: float
    theta_dot: float
    beta_td: float
    steer: float
    omega: float
    yaw_per_stride: float     # dtheta [rad]
    stride_period: float      # [s]: both stances
    stance_times: tuple
    chord: float              # [m] the COM's displacement over the stride
    residual: float

    @property
    def state(self) -> np.ndarray:
        """The left touch-down state (v, delta, theta = 0, theta_dot)."""
        return np.array([self.v, self.delta, 0.0, self.theta_dot])

    @property
    def touchdown_angles(self) -> tuple:
        """(left, right) touch-down angles [rad]."""
        return self.beta_td + self.steer, self.beta_td - self.steer

    @property
    def yaw_rate(self) -> float:
        """The mean yaw rate [rad/s], + counter-clockwise."""
        return self.yaw_per_stride / self.stride_period

    @property
    def radius(self) -> float:
        """The turn's radius [m], signed as the yaw rate (inf straight): of the circle the left touch-downs'
        COM positions lie on, chord / (2 sin(dtheta / 2)); about speed / yaw rate (the speed swings
        within the stride)."""
        if self.yaw_per_stride == 0.0:
            return math.inf
        return self.chord / (2.0 * math.sin(self.yaw_per_stride / 2.0))


def _residual(rm: ReturnMap, x: np.ndarray, beta_td: float, v: float, dtheta: float) -> np.ndarray:
    delta, theta_dot, omega, steer = x
    z = np.array([v, delta, 0.0, theta_dot])
    s = stride(rm, z, beta_td + steer, beta_td - steer, omega)
    return s.state - z - np.array([0.0, 0.0, dtheta, 0.0])


def find_turning_gait(rm: ReturnMap, beta_td: float, speed: float, yaw_per_stride: float,
                      guess: Optional[Sequence[float]] = None, tol: float = 1e-11, max_iter: int = 30,
                      fd_step: float = 1e-7) -> TurningGait:
    """Newton shooting of the stride map (``rm``: :func:`.traverse.traverse_map` on level ground) at
    (beta_td, speed v at the left touch-down, dtheta per stride) for (delta, theta_dot, omega, steer).

    ``guess`` = (delta, theta_dot, omega, steer), default :data:`DEFAULT_GUESS`. NoPeriodicGait where
    Newton does not converge (StanceFailure inside it counts as that)."""
    beta_td = check_leg_angle(beta_td, "beta_td")
    if not (math.isfinite(speed) and speed > 0.0):
        raise ValueError(f"speed must be a finite number > 0 m/s, got {speed!r}")
    if not (math.isfinite(yaw_per_stride) and abs(yaw_per_stride) < math.pi):
        raise ValueError(f"yaw_per_stride must be a finite number in (-pi, pi) rad, got {yaw_per_stride!r}")
    if not rm.incline.level:
        raise ValueError("turning gaits are for level ground (on an incline the heading is not free)")
    v, dtheta = float(speed), float(yaw_per_stride)
    where = f"beta_td={beta_td}, v={v:g} m/s, dtheta={dtheta:g} rad"
    x0 = np.array(guess if guess is not None else DEFAULT_GUESS, dtype=float)
    x, r, _ = newton_shooting(lambda x: _residual(rm, x, beta_td, v, dtheta), x0, _SCALE, where, tol, max_iter,
                              fd_step)
    delta, theta_dot, omega, steer = (float(a) for a in x)
    s = stride(rm, (v, delta, 0.0, theta_dot), beta_td + steer, beta_td - steer, omega)
    return TurningGait(v, delta, theta_dot, beta_td, steer, omega, dtheta, s.period,
                       (s.left.duration, s.right.duration), float(np.hypot(*s.displacement)),
                       float(np.linalg.norm(r)))


def turning_eigenvalues(rm: ReturnMap, gait: TurningGait, rel_step: float = 1e-6) -> tuple:
    """The stride map's four eigenvalues about the turn (angles and omega held; the traverse's
    :func:`.traverse.stride_jacobian`, which takes any gait with its state, angles and omega), and the
    heading one (+1: a turn rotated is a turn)."""
    return eigenvalues_with_heading(stride_jacobian(rm, gait, rel_step))


@dataclass(frozen=True)
class TurningBranch:
    """Steady turns at one (beta_td, speed), from straight to the tightest found, and why it ends."""

    gaits: tuple
    end_reason: str

    @property
    def tightest(self) -> TurningGait:
        return self.gaits[-1]


def turning_branch(rm: ReturnMap, beta_td: float, speed: float, step: float = 0.01, max_yaw: float = 1.0,
                   min_step: float = 1e-3, straight: Optional[Sequence[float]] = None) -> TurningBranch:
    """Continue the turns in dtheta (one sign: that of ``step``) from the straight gait (Newton from
    ``straight`` = (delta, theta_dot, omega, 0), default :data:`DEFAULT_GUESS`: name the straight gait
    meant where the stride map has several), each from the last as its guess (linearly
    extrapolated), the step halved where Newton fails, until ``max_yaw`` or the step falls below
    ``min_step``: the branch and the reason it ends (Newton's or the stance's)."""
    if step == 0.0 or min_step <= 0.0:
        raise ValueError(f"step must be non-zero and min_step > 0, got {step!r}, {min_step!r}")
    gaits = [find_turning_gait(rm, beta_td, speed, 0.0, straight)]
    x = lambda g: np.array([g.delta, g.theta_dot, g.omega, g.steer])    # noqa: E731
    reason = f"|dtheta| reached {max_yaw:g} rad"
    h = float(step)
    while abs(gaits[-1].yaw_per_stride) < max_yaw:
        last = gaits[-1]
        guess = x(last) if len(gaits) < 2 else x(last) + (x(last) - x(gaits[-2])) * (
            h / (last.yaw_per_stride - gaits[-2].yaw_per_stride))
        try:
            gaits.append(find_turning_gait(rm, beta_td, speed, last.yaw_per_stride + h, guess))
        except (NoPeriodicGait, StanceFailure) as exc:
            h *= 0.5
            if abs(h) < min_step:
                reason = f"no turn beyond dtheta = {last.yaw_per_stride:.4f} rad: {exc}"
                break
    return TurningBranch(tuple(gaits), reason)


def straight_guess(gait) -> tuple:
    """The Newton start of a gait table's gait (lls_control.gait_table.GaitPoint) as a turn of dtheta = 0:
    rotated to theta = 0, delta (from the body axis) and theta_dot are the gait's own."""
    return (gait.delta, gait.theta_dot, gait.omega, 0.0)


def steering_gain(rm: ReturnMap, gait, dtheta: float = 0.004) -> float:
    """d steer / d yaw rate [rad per rad/s] of the turns about a gait table's straight gait
    (lls_control.gait_table.GaitPoint): central differences of two turns of +-``dtheta`` per stride."""
    turns = [find_turning_gait(rm, gait.beta_des_td, gait.speed, sign * dtheta, straight_guess(gait))
             for sign in (1.0, -1.0)]
    return (turns[0].steer - turns[1].steer) / (turns[0].yaw_rate - turns[1].yaw_rate)


def turning_gain_rows(rm: ReturnMap, gaits: Sequence) -> tuple:
    """(rows (speed, steer_per_yaw_rate) of lls_control's turning feed-forward table, one per gait;
    the speeds where Newton found no turn next to the straight gait: left out, the table interpolates
    across them. Near 0.74 m/s two of the stride's eigenvalues pass 0.98, the turns' Jacobian is near
    singular.)"""
    rows, skipped = [], []
    for g in gaits:
        try:
            rows.append((float(g.speed), steering_gain(rm, g)))
        except (NoPeriodicGait, StanceFailure):
            skipped.append(float(g.speed))
    return rows, skipped
