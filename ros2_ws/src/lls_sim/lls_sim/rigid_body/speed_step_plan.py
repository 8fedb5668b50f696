"""Speed steps in the rigid-body model: the fewest stances from the gait at one speed to the gait at another.

The MuJoCo robot settles the -0.3 m/s steps into its slow gaits in 10-16 strides (docs/speed_range.md).
This module asks the model of eqs. (1)-(4) itself how fast such a step can be. Starting on the
periodic gait of the table at one speed, it chooses the two inputs of each of N stances, the
touch-down angle beta^TD and eq. (1)'s crank rate omega, so that the N-th touch-down state is the
periodic gait at the other speed::

    x_{k+1} = P(x_k; beta^TD_k, omega_k),   x_0 = x*(v_from),   x_N = x*(v_to)
    x = (v, delta, theta, theta_dot) at touch-down (the mirrored step map, lls_sim.rigid_body.return_map)

P is the compiled stance (:meth:`ReturnMap.lift_off`). The plan is found by shooting with scipy's
:func:`scipy.optimize.least_squares` (weighted terminal error, plus a small penalty on each input's
change from stance to stance). Straight from the start gait the solver can stop in a local minimum
for large steps, so the target is moved along the table from the start speed to the target speed
and each solve starts from the last one's inputs.

Once at x*(v_to), the target gait's own inputs hold it: it is a fixed point of P.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Optional

import numpy as np
from scipy.optimize import least_squares

from lls_control.brake_plan import STANCES, BrakePlan
from lls_control.gait_table import GaitPoint, GaitTable
from lls_control.leg_angle_planner import PlannerParams

from .return_map import ReturnMap, StanceFailure

#: The touch-down state the plan must reach: a deviation of one of these (v [m/s], delta [rad],
#: theta [rad], theta_dot [rad/s]) from the target gait costs as much as 0.01 m/s of speed.
TERMINAL_SCALE = (0.01, 0.033, 0.033, 0.33)
#: A light cost on each input's change from one stance to the next (it picks the smoothest of the many
#: plans that reach the target): 3 rad of beta^TD, or 500 rad/s of omega, cost as much as 0.01 m/s.
CHANGE_SCALE = (3.0, 500.0)
#: How close (in units of :data:`TERMINAL_SCALE`) the last touch-down must come to the target gait.
REACHED = 0.05
#: The inputs' bounds: the touch-down angles the hip reaches (the planner's), and a crank that turns forward.
BETA_RANGE = (PlannerParams.beta_min, PlannerParams.beta_max)
OMEGA_RANGE = (0.0, 60.0)


def gait_state(gait: GaitPoint) -> np.ndarray:
    """The periodic touch-down state (v, delta, theta, theta_dot) of a table gait."""
    return np.array([gait.speed, gait.delta, gait.theta, gait.theta_dot], float)


def roll_stances(rm: ReturnMap, x0, beta_td, omega) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Touch-down states (N+1 rows, from ``x0``), stance durations [s] and lift-off angles beta^LO [rad]
    of N stances with these inputs.

    Raises :class:`StanceFailure` if a stance has no lift-off."""
    x = np.asarray(x0, float)
    states, durations, lift_off = [x], [], []
    for beta, om in zip(beta_td, omega):
        lo = rm.lift_off(*x, float(beta), float(om))
        x = lo.mirrored
        states.append(x)
        durations.append(lo.duration)
        lift_off.append(lo.beta_lo)
    return np.array(states), np.array(durations), np.array(lift_off)


@dataclass(frozen=True)
class SpeedStepPlan:
    """N stances from ``start``'s gait to ``target``'s: the inputs of each, and the touch-down states."""

    start: GaitPoint
    target: GaitPoint
    beta_td: np.ndarray
    omega: np.ndarray
    states: np.ndarray
    durations: np.ndarray
    beta_lo: np.ndarray

    @property
    def stances(self) -> int:
        return len(self.beta_td)

    @property
    def terminal_error(self) -> np.ndarray:
        """The last touch-down state minus the target gait's, in units of :data:`TERMINAL_SCALE`."""
        return (self.states[-1] - gait_state(self.target)) / np.array(TERMINAL_SCALE)

    @property
    def reached(self) -> bool:
        return bool(np.abs(self.terminal_error).max() <= REACHED)

    def as_dict(self) -> dict:
        return {"from": self.start.speed, "to": self.target.speed, "stances": self.stances,
                "reached": self.reached, "terminal_error": self.terminal_error.tolist(),
                "beta_td": self.beta_td.tolist(), "beta_lo": self.beta_lo.tolist(), "omega": self.omega.tolist(),
                "states": self.states.tolist(), "durations": self.durations.tolist()}


def _solve(rm: ReturnMap, start: GaitPoint, target: GaitPoint, stances: int, x_init: np.ndarray) -> np.ndarray:
    x0, xt = gait_state(start), gait_state(target)
    scale, change = np.array(TERMINAL_SCALE), np.array(CHANGE_SCALE)
    failed = np.full(4 + 2 * stances, 1e3)

    def residuals(u):
        beta, om = u[:stances], u[stances:]
        try:
            states, _, _ = roll_stances(rm, x0, beta, om)
        except StanceFailure:
            return failed
        return np.r_[(states[-1] - xt) / scale,
                     np.diff(np.r_[beta, target.beta_des_td]) / change[0],
                     np.diff(np.r_[om, target.omega]) / change[1]]

    lower = np.r_[np.full(stances, BETA_RANGE[0]), np.full(stances, OMEGA_RANGE[0])]
    upper = np.r_[np.full(stances, BETA_RANGE[1]), np.full(stances, OMEGA_RANGE[1])]
    x_init = np.clip(x_init, lower + 1e-6, upper - 1e-6)
    return least_squares(residuals, x_init, diff_step=1e-6, max_nfev=400, bounds=(lower, upper)).x


def plan_speed_step(rm: ReturnMap, table: GaitTable, v_from: float, v_to: float, stances: int,
                    continuation: int = 5, initial: Optional[SpeedStepPlan] = None) -> SpeedStepPlan:
    """The inputs of ``stances`` stances that take the table's gait at ``v_from`` to its gait at ``v_to``
    [m/s], by shooting through ``rm`` with the target moved along the table in ``continuation`` solves;
    or, from the inputs of ``initial`` (a plan from the same start to a nearby target), in one."""
    if int(stances) != stances or stances < 1:
        raise ValueError(f"stances must be an integer >= 1, got {stances!r}")
    lo, hi = table.speed_range
    for name, v in (("v_from", v_from), ("v_to", v_to)):
        if not (np.isfinite(v) and lo <= v <= hi):
            raise ValueError(f"{name} = {v!r} m/s is outside the gait table's [{lo:.3f}, {hi:.3f}] m/s")
    stances = int(stances)
    start = table.lookup(v_from)
    if initial is not None:
        u = _solve(rm, start, table.lookup(v_to), stances, np.r_[initial.beta_td, initial.omega])
    else:
        u = np.r_[np.full(stances, start.beta_des_td), np.full(stances, start.omega)]
        for v in np.linspace(v_from, v_to, continuation + 1)[1:]:
            u = _solve(rm, start, table.lookup(float(v)), stances, u)
    target = table.lookup(v_to)
    beta, om = u[:stances], u[stances:]
    return SpeedStepPlan(start, target, beta, om, *roll_stances(rm, gait_state(start), beta, om))


def fewest_stances(rm: ReturnMap, table: GaitTable, v_from: float, v_to: float, max_stances: int = 12
                   ) -> SpeedStepPlan:
    """The shortest plan (from 1 stance up) that reaches the target gait; the longest tried if none does."""
    plan = None
    for n in range(1, max_stances + 1):
        plan = plan_speed_step(rm, table, v_from, v_to, n)
        if plan.reached:
            break
    return plan


def held_speeds(rm: ReturnMap, plan: SpeedStepPlan, stances: int) -> np.ndarray:
    """The touch-down speeds [m/s] of ``stances`` more stances after the plan, on the target's inputs."""
    n = np.full(stances, plan.target.beta_des_td), np.full(stances, plan.target.omega)
    states, _, _ = roll_stances(rm, plan.states[-1], *n)
    return states[1:, 0]


def brake_plans(rm: ReturnMap, table: GaitTable, starts, drops) -> list:
    """The 3-stance plans of lls_control.brake_plan for every start speed in ``starts`` and drop in ``drops``
    (gait-table speeds [m/s]); ValueError if one does not reach its target gait. Each drop starts from the
    plan of the drop before. The family is smooth up to a drop of 0.2 m/s; beyond it, for starts of
    1.225-1.45 m/s, the solver lands on another branch with a much harder first brake (omega 17 -> 3.5
    rad/s), which no interpolation can follow: so the shipped table ends at 0.2."""
    plans = []
    for v in starts:
        p = None
        for d in sorted(drops):        # each drop starts from the last one's plan
            p = plan_speed_step(rm, table, float(v), float(v - d), STANCES, initial=p)
            if not p.reached:
                raise ValueError(f"no 3-stance plan from {v:.3f} to {v - d:.3f} m/s reaches the target gait "
                                 f"(|error| {np.abs(p.terminal_error).max():.3f} > {REACHED})")
            plans.append(BrakePlan(float(v), float(v - d), tuple(p.beta_td), tuple(p.beta_lo), tuple(p.omega),
                                   tuple(p.durations)))
    return plans
