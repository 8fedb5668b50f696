"""Periodic gaits of the rigid-body LLS on an incline, their energy balance, impulses and eigenvalues.

Up or down the fall line (:mod:`.incline`) the left and right stances stay
mirror images, so a periodic gait is a fixed point of the mirrored step map
as on level ground (:mod:`.periodic_gait`): at a fixed touch-down angle
beta_des^TD and heading delta, Newton shooting solves (v, theta, theta_dot)
and the crank rate omega of eq. (1), which now balances the gravity work as
well as the damper loss. :func:`continue_over_incline` follows one gait
from level ground uphill and downhill until it folds.

Per stance, from touch-down to lift-off (spring force zero at both ends):

    crank work  = integral of F_crank * l'(t)   (eq. 1's rest length driven by the crank; the crank
                                                 carries the spring force, or the whole leg force
                                                 when the damper is across the spring alone)
    damper loss = integral of c * rate^2          (rate: L' or L' - l', ModelConventions.damper_on)
    gravity     = m g * height gained             (m g sin(alpha) along the fall line)

and the mechanical energy (kinetic plus spring) at touch-down and lift-off,
so the balance is ``crank - damper - gravity = E(LO) - E(TD)``, which is
zero on a periodic gait. :func:`stance_balance` integrates these with scipy's DOP853
at rtol 1e-12 alongside the state, apart from the compiled kernel.

Stability on the incline: the step map's Jacobian (:mod:`.stability`, with
the leg-angle law of eqs. 2-4) keeps all five eigenvalues. On level ground
one of them is -1, the rotation symmetry (a turned gait is a gait); on a
slope the fall line breaks that symmetry, and that eigenvalue (the
*heading* eigenvalue here) says whether the runner turns back to the fall
line (|lambda| < 1) or away from it.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Optional, Sequence

import numpy as np
from scipy.integrate import solve_ivp

from lls_control.leg_angle_law import LegAngleGains

from . import stance as st
from .incline import STANDARD_GRAVITY, Incline
from .params import ADOPTED_CONVENTIONS, SECTION_IV_A, LLSParams, ModelConventions
from .periodic_gait import PeriodicGait, continue_branch, find_periodic_gait
from .return_map import ReturnMap, StanceFailure
from .stability import eigenvalues_with_heading, stance_jacobian, step_jacobian
from .sweeps import check_grid


@dataclass(frozen=True)
class StanceBalance:
    """Energy [J] and leg-force impulse [N s] of one stance of a gait.

    lateral_impulse: the leg's impulse on the body along x of W, across the
    running direction. For a left stance (every stance of the mirrored
    map) that is positive away from the stance foot (the leg pushes outward,
    as in level LLS running), negative towards it (the leg pulls the body
    to its foot: towards the midline); for a right stance
    (:func:`stance_balance_at` with side "right") the sign is the other way.
    fore_aft_impulse: along y of W, the running direction (positive forward).
    """

    crank_work: float
    damper_loss: float
    gravity_work: float
    mechanical_change: float
    lateral_impulse: float
    fore_aft_impulse: float
    peak_force: float
    min_force: float

    @property
    def residual(self) -> float:
        """crank - damper - gravity - mechanical energy change [J]: zero up to the integration tolerance."""
        return self.crank_work - self.damper_loss - self.gravity_work - self.mechanical_change


@dataclass(frozen=True)
class InclineGait:
    """A periodic gait on an incline, with its energy balance and eigenvalues (gains of eqs. 2-4)."""

    incline: Incline
    gait: PeriodicGait
    balance: StanceBalance
    eigenvalues: np.ndarray
    heading_eigenvalue: complex

    @property
    def max_eig(self) -> float:
        return float(np.max(np.abs(self.eigenvalues)))


def stance_balance(rm: ReturnMap, gait: PeriodicGait, rtol: float = 1e-12) -> StanceBalance:
    """Energy balance and impulses of the gait's left stance, integrated by scipy's DOP853.

    The stance is integrated for the compiled kernel's duration (its lift-off)
    from the gait's touch-down state; the work integrals ride along as extra
    states.
    """
    return stance_balance_at(rm, gait.v, gait.delta, gait.theta, gait.theta_dot, gait.beta_td, gait.omega,
                             gait.step_period, "left", rtol)


def stance_balance_at(rm: ReturnMap, v: float, delta: float, theta: float, theta_dot: float, beta_td: float,
                      omega: float, duration: float, side: str = "left", rtol: float = 1e-12) -> StanceBalance:
    """:func:`stance_balance` of one stance of ``side`` from a touch-down state, for ``duration`` [s] (its
    lift-off). The impulses are the x (lateral) and y (fore-aft) components in W: a left stance pushes
    outward along +x, a right one along -x."""
    s0, P, _ = rm._setup(v, delta, theta, theta_dot, beta_td, omega, side)
    p = rm.params
    spring_rate = P[st.P_DAMPER] == st.DAMPER_SPRING
    gx, gy = P[st.P_GX], P[st.P_GY]
    forces = {"peak": 0.0, "min": math.inf}

    def rhs(t, y):
        s = y[:6]
        ux, uy, L, Ldot, l, ldot, rx, ry = st.leg_kinematics(t, s, P)
        f_spring = p.k * (l - L)
        rate = Ldot - ldot if spring_rate else Ldot
        f = f_spring - p.c * rate
        ds = np.empty(11)
        ds[0:3] = s[3:6]
        ds[3] = f * ux / p.m + gx
        ds[4] = f * uy / p.m + gy
        ds[5] = (rx * f * uy - ry * f * ux) / p.I
        ds[6] = (f if spring_rate else f_spring) * ldot   # crank power
        ds[7] = p.c * rate * rate                    # damper loss
        ds[8] = -p.m * (gx * s[3] + gy * s[4])       # power against gravity
        ds[9] = f * ux                               # impulse, x of W
        ds[10] = f * uy                              # impulse, y of W
        return ds

    y0 = np.concatenate([s0, np.zeros(5)])
    sol = solve_ivp(rhs, (0.0, duration), y0, method="DOP853", rtol=rtol, atol=1e-14, dense_output=True)
    if not sol.success:
        raise StanceFailure(f"scipy could not integrate the stance: {sol.message}")
    y1 = sol.y[:, -1]
    for t in np.linspace(0.0, duration, 401):
        s = sol.sol(t)[:6]
        f = st.leg_forces(t, s, P)[0]
        forces["peak"] = max(forces["peak"], f)
        forces["min"] = min(forces["min"], f)

    def mechanical(t, y):
        _, _, L, _, l, _, _, _ = st.leg_kinematics(t, y[:6], P)
        return 0.5 * p.m * (y[3] ** 2 + y[4] ** 2) + 0.5 * p.I * y[5] ** 2 + 0.5 * p.k * (l - L) ** 2

    return StanceBalance(crank_work=float(y1[6]), damper_loss=float(y1[7]), gravity_work=float(y1[8]),
                         mechanical_change=float(mechanical(duration, y1) - mechanical(0.0, y0)), lateral_impulse=float(y1[9]),
                         fore_aft_impulse=float(y1[10]), peak_force=float(forces["peak"]),
                         min_force=float(forces["min"]))


def incline_eigenvalues(rm: ReturnMap, gait: PeriodicGait, gains: LegAngleGains) -> tuple:
    """All five eigenvalues of the controlled step map, and the one that is the rotation (-1) on level
    ground (the eigenvalue whose eigenvector leans most on theta)."""
    return eigenvalues_with_heading(step_jacobian(stance_jacobian(rm, gait), gains))


def incline_gait(rm: ReturnMap, gait: PeriodicGait, gains: LegAngleGains) -> InclineGait:
    lam, heading = incline_eigenvalues(rm, gait, gains)
    return InclineGait(rm.incline, gait, stance_balance(rm, gait), lam, heading)


def incline_branch(
    alphas: Sequence[float],
    beta_td: float = 1.04,
    delta: float = 0.16,
    params: LLSParams = SECTION_IV_A,
    conventions: ModelConventions = ADOPTED_CONVENTIONS,
    gravity: float = STANDARD_GRAVITY,
    release_angle: Optional[float] = None,
) -> list[Optional[tuple[ReturnMap, PeriodicGait]]]:
    """The gait at (beta_td, delta) continued over the incline angles ``alphas`` [rad], up the fall line
    (negative alpha: down it), with gravity [m/s^2]; ``release_angle`` [rad] with a clawed foot
    (``conventions.liftoff_on == 'claw'``: ReturnMap). (return map, gait) per alpha, from the alpha
    nearest 0 both ways (periodic_gait.continue_branch): None where the gait has folded."""
    a = check_grid("alphas", alphas)
    if np.any(np.abs(a) > math.pi / 2):
        raise ValueError(f"alphas must be within [-pi/2, pi/2] rad, got {a.min():g}..{a.max():g}")

    def solve(alpha, guess):
        rm = ReturnMap(params, conventions, incline=Incline(alpha, 0.0, gravity), release_angle=release_angle)
        return rm, find_periodic_gait(rm, beta_td, delta, guess=guess)

    return continue_branch(a, int(np.argmin(np.abs(a))), solve, lambda found: _unknowns(found[1]))


def gait_at_incline(
    alpha: float,
    beta_td: float = 1.04,
    delta: float = 0.16,
    params: LLSParams = SECTION_IV_A,
    conventions: ModelConventions = ADOPTED_CONVENTIONS,
    gravity: float = STANDARD_GRAVITY,
) -> tuple[ReturnMap, PeriodicGait]:
    """The gait at (beta_td, delta) continued from level ground up to ``alpha`` [rad] (uphill positive) in
    0.25 deg steps: (return map, gait) there. ValueError naming where the branch ends if it folds first."""
    steps = max(2, int(math.ceil(abs(alpha) / math.radians(0.25))) + 1)
    branch = incline_branch(np.linspace(0.0, alpha, steps), beta_td, delta, params, conventions, gravity)
    if branch[-1] is None:
        reached = max((abs(rm.incline.alpha) for rm, _ in filter(None, branch)), default=0.0)
        raise ValueError(f"no periodic gait at an incline of {math.degrees(alpha):+.2f} deg (uphill +): the "
                         f"rigid-body model's gait at beta_des^TD = {beta_td}, delta = {delta} (l_dev = "
                         f"{params.l_dev:g} m) ends at {math.degrees(reached):.2f} deg that way (docs/slopes.md)")
    return branch[-1]


def continue_over_incline(
    alphas: Sequence[float],
    beta_td: float = 1.04,
    delta: float = 0.16,
    params: LLSParams = SECTION_IV_A,
    conventions: ModelConventions = ADOPTED_CONVENTIONS,
    gains: LegAngleGains = LegAngleGains(),
    gravity: float = STANDARD_GRAVITY,
    release_angle: Optional[float] = None,
) -> list[Optional[InclineGait]]:
    """:func:`incline_branch` with each gait's energy balance, impulses and eigenvalues (gains of eq. 2)."""
    branch = incline_branch(alphas, beta_td, delta, params, conventions, gravity, release_angle)
    return [None if found is None else incline_gait(*found, gains) for found in branch]


def _unknowns(g: PeriodicGait) -> np.ndarray:
    return np.array([g.v, g.theta, g.theta_dot, g.omega])
