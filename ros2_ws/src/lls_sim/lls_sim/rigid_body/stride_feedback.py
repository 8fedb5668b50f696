"""Stride-level state feedback: holding the steep-climb gaits that the leg-angle law of eq. (2) cannot hold.

A crank with a longer stroke has periodic gaits up a 10 deg slope (docs/slopes.md, "A design that climbs
10 deg"), but in them the body's yaw swings up by a factor of 1.5-2 from one stance to the next. Eq. (2)
feeds back the leg angle alone, and no gains (c1, c2) of it, with or without the crank rate re-read from
the speed, bring that mode inside the unit circle. Yaw is what the robot's gyro measures, so this module
feeds the whole touch-down state back, through both of a stance's inputs.

Linearised at a periodic gait of the mirrored step map (every stance a left one, :mod:`.return_map`)::

    x_{n+1} - x* = A (x_n - x*) + B (u_n - u*)
    x = (v, delta, theta, theta_dot) at touch-down,  u = (beta^TD, omega)  (eq. 1's crank rate)

with ``[A | B]`` the first four rows of the stance Jacobian (:func:`.stability.stance_jacobian`). The
discrete LQR of scipy (:func:`scipy.linalg.solve_discrete_are`) gives ``u_n = u* - K (x_n - x*)``. The
weights follow Bryson's rule: a deviation of one ``scale`` costs 1.

:func:`run_strides` applies the law to the nonlinear map (the compiled stance), stance by stance.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, replace
import numpy as np
from scipy.linalg import solve_discrete_are

from .incline import STANDARD_GRAVITY
from lls_control.leg_angle_law import LegAngleGains

from .incline_gaits import gait_at_incline
from .params import ADOPTED_CONVENTIONS, SECTION_IV_A, LLSParams, ModelConventions
from .periodic_gait import NoPeriodicGait, PeriodicGait, find_periodic_gait
from .return_map import ReturnMap, StanceFailure
from .stability import stance_jacobian, step_jacobian

#: (v [m/s], delta [rad], theta [rad], theta_dot [rad/s]) and (beta^TD [rad], omega [rad/s])
STATE_NAMES = ("v", "delta", "theta", "theta_dot")
INPUT_NAMES = ("beta_td", "omega")


@dataclass(frozen=True)
class FeedbackWeights:
    """Bryson's rule: the deviation of each state and input that costs 1 in the LQR's quadratic cost."""

    state_scale: tuple = (0.05, 0.05, 0.05, 0.5)
    input_scale: tuple = (0.05, 5.0)

    def __post_init__(self) -> None:
        for name, values, n in (("state_scale", self.state_scale, 4), ("input_scale", self.input_scale, 2)):
            if len(values) != n or not all(math.isfinite(v) and v > 0.0 for v in values):
                raise ValueError(f"FeedbackWeights.{name} = {values!r} is invalid: must be {n} finite numbers > 0")


@dataclass(frozen=True)
class StrideFeedback:
    """u = u* - K (x - x*) at each touch-down, from the linearisation (A, B) at the gait (x*, u*)."""

    x_star: np.ndarray
    u_star: np.ndarray
    K: np.ndarray
    A: np.ndarray
    B: np.ndarray

    def inputs(self, x) -> np.ndarray:
        """(beta^TD, omega) for a stance that starts in touch-down state ``x`` (mirrored, a left stance)."""
        return self.u_star - self.K @ (np.asarray(x, float) - self.x_star)

    def open_loop_eigenvalues(self) -> np.ndarray:
        """Of A: the gait with both inputs held at u* (beta^TD held, omega fixed: the original LLS)."""
        return np.linalg.eigvals(self.A)

    def closed_loop_eigenvalues(self) -> np.ndarray:
        return np.linalg.eigvals(self.A - self.B @ self.K)

    def held(self) -> "StrideFeedback":
        """The same gait with no feedback (K = 0)."""
        return replace(self, K=np.zeros_like(self.K))


def design_stride_feedback(rm: ReturnMap, gait: PeriodicGait, weights: FeedbackWeights = FeedbackWeights()
                           ) -> StrideFeedback:
    """The LQR stride feedback at ``gait`` (a periodic gait of ``rm``'s mirrored map)."""
    D = stance_jacobian(rm, gait)
    A, B = D[:4, :4], D[:4, 4:6]
    Q = np.diag(1.0 / np.square(weights.state_scale))
    R = np.diag(1.0 / np.square(weights.input_scale))
    P = solve_discrete_are(A, B, Q, R)
    K = np.linalg.solve(R + B.T @ P @ B, B.T @ P @ A)
    x_star = np.array([gait.v, gait.delta, gait.theta, gait.theta_dot])
    return StrideFeedback(x_star, np.array([gait.beta_td, gait.omega]), K, A, B)


def best_leg_angle_law(D: np.ndarray, c_range: float = 2.0, slope_range: float = 200.0) -> tuple:
    """What eq. (2) can do for the gait of stance Jacobian ``D``: the smallest max |eigenvalue| over
    (c1, c2) in [-c_range, c_range] (step 0.1) and crank-rate slopes d omega / d v in [-slope_range,
    slope_range] (step 20; the speed loop re-reading omega), as (max |eig|, c1, c2, slope)."""
    best = (math.inf, 0.0, 0.0, 0.0)
    gains = np.round(np.arange(-c_range, c_range + 1e-9, 0.1), 2)
    for c1 in gains:
        for c2 in gains:
            for slope in np.arange(-slope_range, slope_range + 1e-9, 20.0):
                m = float(np.max(np.abs(np.linalg.eigvals(step_jacobian(D, LegAngleGains(c1, c2), slope)))))
                if m < best[0]:
                    best = (m, float(c1), float(c2), float(slope))
    return best


@dataclass(frozen=True)
class StrideRun:
    """Stances run under a feedback: the touch-down states (one row per stance, and the last lift-off),
    the inputs of each stance, and why it stopped ('' if it ran them all)."""

    states: np.ndarray
    inputs: np.ndarray
    failure: str

    @property
    def stances(self) -> int:
        return len(self.inputs)

    @property
    def strides(self) -> int:
        return self.stances // 2


def run_strides(rm: ReturnMap, feedback: StrideFeedback, x0, stances: int) -> StrideRun:
    """Up to ``stances`` stances of the nonlinear map from touch-down state ``x0``, each with the inputs
    ``feedback`` gives for its touch-down state; stops at a stance with no lift-off, or a beta^TD outside
    (0, pi/2)."""
    x = np.asarray(x0, float).copy()
    states, inputs, failure = [x.copy()], [], ""
    for _ in range(int(stances)):
        u = feedback.inputs(x)
        if not 0.0 < u[0] < math.pi / 2:
            failure = f"beta^TD {u[0]:.3f} rad outside (0, pi/2)"
            break
        try:
            lo = rm.lift_off(x[0], x[1], x[2], x[3], u[0], u[1])
        except StanceFailure as exc:
            failure = str(exc)
            break
        inputs.append(u)
        x = lo.mirrored
        states.append(x.copy())
    return StrideRun(np.array(states), np.array(inputs).reshape(-1, 2), failure)


def climbing_gait(alpha: float, crank_length: float, beta_td: float = 1.04, delta: float = 0.4,
                  params: LLSParams = SECTION_IV_A, conventions: ModelConventions = ADOPTED_CONVENTIONS,
                  gravity: float = STANDARD_GRAVITY, start_delta: float = 0.5) -> tuple[ReturnMap, PeriodicGait]:
    """The periodic gait at (beta_td, delta) up an incline ``alpha`` [rad] with eq. (1)'s crank of length
    ``crank_length`` [m] (l_dev): continued from level ground at ``start_delta`` (where the longer
    cranks have their level gaits), then over delta at that incline. ValueError where it folds."""
    rm, gait = gait_at_incline(alpha, beta_td, start_delta, replace(params, l_dev=crank_length), conventions,
                               gravity)
    n = max(2, int(math.ceil(abs(delta - start_delta) / 0.05)) + 1)
    for d in np.linspace(start_delta, delta, n)[1:]:
        try:
            gait = find_periodic_gait(rm, beta_td, float(d), guess=(gait.v, gait.theta, gait.theta_dot, gait.omega))
        except (NoPeriodicGait, StanceFailure) as exc:
            raise ValueError(f"no periodic gait at delta = {d:.3f} rad on the way from {start_delta} to "
                             f"{delta} at {math.degrees(alpha):.2f} deg: {exc}") from exc
    return rm, gait

