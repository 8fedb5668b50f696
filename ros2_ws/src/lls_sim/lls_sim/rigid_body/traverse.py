"""Periodic gaits across the fall line of an incline (the traverse), by the stride map.

Up or down the fall line the left and right stances are mirror images and a
periodic gait is a fixed point of the mirrored step map (:mod:`.periodic_gait`).
Across it, gravity's in-plane part ``m g sin(alpha)`` has a component across
the course, which pulls the runner downhill in both stances: the stances are
no longer mirror images. A periodic gait is then a fixed point of the *stride
map*, a left stance and then a right one, both computed in the paper frame W
(:class:`.return_map.ReturnMap` with ``mirrored=False``):

    z_{n+2} = R( L(z_n, beta_L^TD), beta_R^TD ),   z = (v, delta, theta, theta_dot) at a left touch-down

The legs hold the course against the pull as the planner's heading hold does
(lls_control.heading_hold): the left leg lands at ``beta_td + steer`` and the
right at ``beta_td - steer``. At a fixed touch-down angle beta_td and speed
v at the left touch-down (the planner's gaits are for a speed), Newton
shooting solves the five unknowns ``(delta, theta, theta_dot, omega,
steer)`` from five conditions: the stride returns to its touch-down state
(four), and the stride's COM displacement is along +y of W, the running
direction the incline's ``heading`` names (one). (Held at the level gait's
delta instead, the branch runs away: 1.40 m/s at 1.4 deg, 4.9 m/s at 2 deg.)

The touch-down angles are held in this map (no leg-angle law of eq. 2 and
no heading loop). Its Jacobian gives the stride's eigenvalues (on level ground, the squares of the mirrored step map's; the
rotation symmetry is the eigenvalue +1 there, the *heading* eigenvalue here).
Over a periodic stride along the contour no height is gained, so the crank's
work pays the damper alone, and the legs' lateral impulses carry gravity's
pull across the course: ``J_x(left) + J_x(right) + m g_x T_stride = 0``.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import Optional, Sequence

import numpy as np

from lls_control.conventions import check_leg_angle
from lls_control.heading_hold import HeadingHoldParams

from .incline import STANDARD_GRAVITY, Incline
from .incline_gaits import StanceBalance, stance_balance_at
from .params import ADOPTED_CONVENTIONS, SECTION_IV_A, LLSParams, ModelConventions
from .periodic_gait import continue_branch, newton_shooting
from .return_map import LiftOff, ReturnMap
from .stability import eigenvalues_with_heading
from .sweeps import check_grid

#: scale of the Newton unknowns (delta, theta, theta_dot, omega, steer) for the finite differences
_SCALE = np.array([1.0, 1.0, 10.0, 20.0, 1.0])


@dataclass(frozen=True)
class Stride:
    """A left stance then a right one: the next left touch-down state, COM displacement in W [m], and
    both lift-offs (W, not mirrored)."""

    state: np.ndarray
    displacement: np.ndarray
    left: LiftOff
    right: LiftOff

    @property
    def period(self) -> float:
        """The stride's duration [s]: both stances."""
        return self.left.duration + self.right.duration


@dataclass(frozen=True)
class TraverseGait:
    """A periodic stride across the fall line: the left touch-down state (W), the legs' touch-down angles
    ``beta_td +- steer`` [rad], the crank rate omega [rad/s], the lift-off angles and stance times."""

    v: float
    delta: float
    theta: float
    theta_dot: float
    beta_td: float
    steer: float
    omega: float
    beta_lo: tuple
    stance_times: tuple
    residual: float
    iterations: int

    @property
    def state(self) -> np.ndarray:
        """The left touch-down state (v, delta, theta, theta_dot)."""
        return np.array([self.v, self.delta, self.theta, self.theta_dot])

    @property
    def touchdown_angles(self) -> tuple:
        """(left, right) touch-down angles [rad]."""
        return self.beta_td + self.steer, self.beta_td - self.steer

    @property
    def stride_period(self) -> float:
        """The stride's duration [s]: both stances."""
        return float(sum(self.stance_times))


def traverse_map(params: LLSParams = SECTION_IV_A, conventions: ModelConventions = ADOPTED_CONVENTIONS,
                 incline: Incline = Incline(), **kwargs) -> ReturnMap:
    """The per-side stance map (W frame, no mirroring) for a running plane in any direction."""
    return ReturnMap(params, conventions, incline=incline, mirrored=False, **kwargs)


def stride(rm: ReturnMap, state: Sequence[float], beta_left: float, beta_right: float, omega: float) -> Stride:
    """One stride from a left touch-down ``state`` = (v, delta, theta, theta_dot): StanceFailure if either
    stance fails."""
    v, delta, theta, theta_dot = (float(x) for x in state)
    left, d_left = rm.lift_off_displaced(v, delta, theta, theta_dot, beta_left, omega, "left")
    right, d_right = rm.lift_off_displaced(left.v, left.delta, left.theta, left.theta_dot, beta_right, omega,
                                           "right")
    return Stride(np.array([right.v, right.delta, right.theta, right.theta_dot]), d_left + d_right, left, right)


def _residual(rm: ReturnMap, x: np.ndarray, beta_td: float, v: float) -> np.ndarray:
    delta, theta, theta_dot, omega, steer = x
    z = np.array([v, delta, theta, theta_dot])
    s = stride(rm, z, beta_td + steer, beta_td - steer, omega)
    # the course: the stride's displacement along +y of W (its x part over its length)
    return np.append(s.state - z, s.displacement[0] / max(abs(s.displacement[1]), 1e-9))


def find_traverse_gait(rm: ReturnMap, beta_td: float, speed: float, guess: Optional[Sequence[float]] = None,
                       tol: float = 1e-11, max_iter: int = 30, fd_step: float = 1e-7) -> TraverseGait:
    """Newton shooting of the stride map at (beta_td, speed v at the left touch-down) for
    (delta, theta, theta_dot, omega, steer).

    ``guess`` = (delta, theta, theta_dot, omega, steer); default: the Fig. 7 gait's neighbourhood with no
    steer. NoPeriodicGait where Newton does not converge."""
    beta_td = check_leg_angle(beta_td, "beta_td")
    if not (math.isfinite(speed) and speed > 0.0):
        raise ValueError(f"speed must be a finite number > 0 m/s, got {speed!r}")
    v = float(speed)
    where = f"beta_td={beta_td}, v={v:g} m/s"
    x = np.array(guess if guess is not None else (0.16, -0.02, -0.9, 23.0, 0.0), dtype=float)

    def F(x):
        return _residual(rm, x, beta_td, v)

    x, r, it = newton_shooting(F, x, _SCALE, where, tol, max_iter, fd_step)
    delta, theta, theta_dot, omega, steer = (float(a) for a in x)
    s = stride(rm, (v, delta, theta, theta_dot), beta_td + steer, beta_td - steer, omega)
    return TraverseGait(v, delta, theta, theta_dot, beta_td, steer, omega,
                        (s.left.beta_lo, s.right.beta_lo), (s.left.duration, s.right.duration),
                        float(np.linalg.norm(r)), it)


def stride_jacobian(rm: ReturnMap, gait: TraverseGait, rel_step: float = 1e-6) -> np.ndarray:
    """4x4 central-difference Jacobian of the stride map on (v, delta, theta, theta_dot), the touch-down
    angles and omega held."""
    z0 = gait.state
    scale = np.array([max(gait.v, 0.1), 1.0, 1.0, 10.0])
    bl, br = gait.touchdown_angles
    J = np.empty((4, 4))
    for j in range(4):
        h = rel_step * scale[j]
        zp, zm = z0.copy(), z0.copy()
        zp[j] += h
        zm[j] -= h
        J[:, j] = (stride(rm, zp, bl, br, gait.omega).state - stride(rm, zm, bl, br, gait.omega).state) / (2 * h)
    return J


def traverse_eigenvalues(rm: ReturnMap, gait: TraverseGait) -> tuple:
    """The stride's four eigenvalues (angles held), and the heading one: +1 on level ground (the rotation),
    the eigenvalue whose eigenvector leans most on theta."""
    return eigenvalues_with_heading(stride_jacobian(rm, gait))


@dataclass(frozen=True)
class TraverseAnalysis:
    """A traverse gait with both stances' energy balance and impulses (W) and the stride's eigenvalues."""

    incline: Incline
    gait: TraverseGait
    left: StanceBalance
    right: StanceBalance
    eigenvalues: np.ndarray
    heading_eigenvalue: complex

    @property
    def max_eig(self) -> float:
        return float(np.max(np.abs(self.eigenvalues)))

    @property
    def outward_impulses(self) -> tuple:
        """(left, right) lateral impulse [N s] away from each leg's foot (+: the leg pushes, -: it pulls)."""
        return self.left.lateral_impulse, -self.right.lateral_impulse

    @property
    def uphill_side(self) -> Optional[str]:
        """The leg whose foot is on the uphill side of the course ('right' for 0 < heading < pi; on level
        ground the side that is uphill once the plane tilts), None for a heading up or down the fall line."""
        if abs(math.sin(self.incline.heading)) < 1e-12:
            return None
        return "right" if math.sin(self.incline.heading) > 0.0 else "left"

    @property
    def uphill_leg(self) -> tuple:
        """The uphill leg's (outward lateral impulse [N s], stance time [s], peak force [N])."""
        if self.uphill_side is None:
            raise ValueError("no uphill leg up or down the fall line")
        i = 1 if self.uphill_side == "right" else 0
        stance = (self.left, self.right)[i]
        return self.outward_impulses[i], self.gait.stance_times[i], stance.peak_force

    @property
    def crank_work(self) -> float:
        return self.left.crank_work + self.right.crank_work

    @property
    def damper_loss(self) -> float:
        return self.left.damper_loss + self.right.damper_loss

    @property
    def gravity_work(self) -> float:
        return self.left.gravity_work + self.right.gravity_work

    @property
    def balance_residual(self) -> float:
        """crank - damper - gravity over the stride [J]: zero on a periodic stride up to the tolerances."""
        return self.crank_work - self.damper_loss - self.gravity_work


def analyse_traverse(rm: ReturnMap, gait: TraverseGait) -> TraverseAnalysis:
    """Both stances of ``gait`` integrated apart from the compiled kernel (scipy DOP853: energy balance and
    W-frame impulses, :func:`.incline_gaits.stance_balance_at`) and the stride's eigenvalues."""
    bl, br = gait.touchdown_angles
    s = stride(rm, gait.state, bl, br, gait.omega)
    left = stance_balance_at(rm, gait.v, gait.delta, gait.theta, gait.theta_dot, bl, gait.omega,
                             s.left.duration, "left")
    r = s.left
    right = stance_balance_at(rm, r.v, r.delta, r.theta, r.theta_dot, br, gait.omega, s.right.duration, "right")
    lam, heading = traverse_eigenvalues(rm, gait)
    return TraverseAnalysis(rm.incline, gait, left, right, lam, heading)


def traverse_branch(alphas: Sequence[float], heading: float = math.pi / 2, beta_td: float = 1.04,
                    speed: float = 1.0254638425877936, guess: Optional[Sequence[float]] = None,
                    params: LLSParams = SECTION_IV_A, conventions: ModelConventions = ADOPTED_CONVENTIONS,
                    gravity: float = STANDARD_GRAVITY) -> list[Optional[tuple[ReturnMap, TraverseGait]]]:
    """The traverse gait at (beta_td, speed [m/s]; the default is the Fig. 7 gait's) continued over the
    incline angles ``alphas`` [rad] for the running direction ``heading`` [rad] from the uphill fall line
    (pi/2: uphill on the runner's right). ``guess`` (delta, theta, theta_dot, omega, steer) starts the
    solve at the alpha nearest 0 (:func:`level_guess`). (stance map, gait) per alpha, from there both
    ways (periodic_gait.continue_branch); None where the gait has ended."""
    a = check_grid("alphas", alphas)
    if np.any(np.abs(a) > math.pi / 2):
        raise ValueError(f"alphas must be within [-pi/2, pi/2] rad, got {a.min():g}..{a.max():g}")
    if not math.isfinite(heading):
        raise ValueError(f"heading must be a finite angle [rad], got {heading!r}")

    def solve(alpha, guess):
        rm = traverse_map(params, conventions, Incline(alpha, heading, gravity))
        return rm, find_traverse_gait(rm, beta_td, speed, guess=guess)

    def unknowns(found):
        g = found[1]
        return np.array([g.delta, g.theta, g.theta_dot, g.omega, g.steer])

    return continue_branch(a, int(np.argmin(np.abs(a))), solve, unknowns, guess)


def level_guess(gait) -> tuple:
    """Newton's start (delta, theta, theta_dot, omega, steer) from a level-ground gait (a gait table's
    GaitPoint or a PeriodicGait): the traverse at alpha = 0 is that gait, unsteered."""
    return (gait.delta, gait.theta, gait.theta_dot, gait.omega, 0.0)



#: The heading hold's integral gain across the fall line [rad per rad of heading error per touch-down],
#: measured on the MuJoCo robot at 1 deg and 1.0 m/s over 60 s (docs/slopes.md): the proportional hold
#: alone ended 8.2 deg off its course, with this integral 1.4 deg, with the steer below as feed-forward
#: too within 1 deg; at 1.5 deg only the last held the gait.
TRAVERSE_INTEGRAL_GAIN = 0.02


def traverse_steer(incline: Incline, gait, max_step: float = math.radians(0.5)) -> float:
    """The steady steer [rad] (left +, right -) of the traverse stride at the level ``gait``'s beta_td and
    speed (a gait table's GaitPoint), continued from level ground to ``incline`` in steps of at most
    ``max_step`` [rad]. 0 up or down the fall line; ValueError where the stride branch has ended before
    ``incline``. The touch-down angles are held in this stride map; the robot's planner runs the
    leg-angle law of eq. (2) under the steer, which shifts the two legs unevenly by itself, so the
    steer is a feed-forward for the heading hold's integral to correct, not the exact steady value."""
    if incline.along_fall_line:
        return 0.0
    steps = max(2, int(math.ceil(abs(incline.alpha) / max_step)) + 1)
    branch = traverse_branch(np.linspace(0.0, incline.alpha, steps), incline.heading, gait.beta_des_td,
                             gait.speed, level_guess(gait), gravity=incline.g)
    if branch[-1] is None:
        raise ValueError(f"no periodic traverse stride at {math.degrees(incline.alpha):.2f} deg for the "
                         f"{gait.speed:.3f} m/s gait (docs/slopes.md)")
    return float(branch[-1][1].steer)


def traverse_hold(incline: Incline, gait, hold: HeadingHoldParams) -> HeadingHoldParams:
    """The heading hold for running on ``incline`` from the level ``gait``: across the fall line ``hold``
    with :func:`traverse_steer` as its feed-forward and :data:`TRAVERSE_INTEGRAL_GAIN`; up or down the
    fall line, or with the hold off (gain 0), ``hold`` unchanged. Used by the MuJoCo runner and by
    ``lls_analysis steer`` (the graph's planner parameters), so both steer alike."""
    if incline.along_fall_line or hold.gain == 0.0:
        return hold
    return replace(hold, feedforward=traverse_steer(incline, gait), integral_gain=TRAVERSE_INTEGRAL_GAIN)
