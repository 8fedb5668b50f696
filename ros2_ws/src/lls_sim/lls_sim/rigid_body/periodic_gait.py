"""Periodic gaits of the rigid-body LLS by Newton shooting, and continuation over a (beta, delta) grid.

A periodic gait is a fixed point of the mirrored step map (return_map):
``S(lift_off(z, beta_td)) = z`` with z = (v, delta, theta, theta_dot).
On it the leg-angle law returns beta_td = beta_des^TD when beta^LO =
beta_des^LO, so (beta_des^TD, beta_des^LO) = (beta_td, beta_lo of the gait)
and eq. (4) keeps it periodic for any (c1, c2).

Unknowns (our choice, documented in docs/rigid_body_model.md): fix the
touch-down angle beta_des^TD and the heading delta (the paper's surface
coordinates) and solve the 4 periodicity equations for
``(v, theta, theta_dot, omega)``: with damping and actuation the energy
balance is not automatic, and the crank rate omega is the actuation
parameter that balances it ("omega depends on the frequency of the
system").  In the conservative LLS (c = 0, l_dev = 0) omega does nothing and
energy is conserved, so the speed v is fixed instead and (delta, theta,
theta_dot) are solved from the periodicity equations (least squares, since
one of the four is implied by energy conservation).
"""
from __future__ import annotations

import math
from dataclasses import asdict, dataclass
from typing import Callable, Optional, Sequence

import numpy as np

from lls_control.conventions import check_leg_angle

from .return_map import ReturnMap, StanceFailure


class NoPeriodicGait(RuntimeError):
    """Newton shooting did not converge."""


@dataclass(frozen=True)
class PeriodicGait:
    """A periodic gait: touch-down state of a left stance, leg angles, crank rate, step period."""

    v: float
    delta: float
    theta: float
    theta_dot: float
    beta_td: float
    beta_lo: float
    omega: float
    step_period: float
    residual: float
    iterations: int

    @property
    def state(self) -> np.ndarray:
        return np.array([self.v, self.delta, self.theta, self.theta_dot])

    @property
    def Z(self) -> np.ndarray:
        """Touch-down state augmented with the touch-down angle (the controlled step map's state)."""
        return np.array([self.v, self.delta, self.theta, self.theta_dot, self.beta_td])

    @property
    def stride_frequency(self) -> float:
        return 1.0 / (2.0 * self.step_period)

    def as_dict(self) -> dict:
        return asdict(self)


def _periodicity_residual(rm: ReturnMap, v, delta, theta, theta_dot, beta, omega) -> np.ndarray:
    lo = rm.lift_off(v, delta, theta, theta_dot, beta, omega)
    return lo.mirrored - np.array([v, delta, theta, theta_dot])


def newton_shooting(F: Callable, x, scale, where: str, tol: float = 1e-11, max_iter: int = 30,
                    fd_step: float = 1e-7) -> tuple:
    """Newton's method on the square system F(x) = 0 with a forward-difference Jacobian (steps
    ``fd_step * scale``) and a halving line search: (x, F(x), iterations). NoPeriodicGait, naming
    ``where``, if the guess's stance fails, the Jacobian is singular, the line search fails or ``tol``
    is not reached in ``max_iter`` steps. Used for the mirrored gaits here and the traverse's strides
    (:mod:`.traverse`)."""
    x = np.array(x, dtype=float)
    try:
        r = F(x)
    except StanceFailure as exc:
        raise NoPeriodicGait(f"initial guess {x.tolist()} fails: {exc}") from None
    n = len(x)
    for it in range(1, max_iter + 1):
        J = np.empty((n, n))
        for j in range(n):
            dx = np.zeros(n)
            dx[j] = fd_step * scale[j]
            J[:, j] = (F(x + dx) - r) / dx[j]
        try:
            step = np.linalg.solve(J, -r)
        except np.linalg.LinAlgError:
            raise NoPeriodicGait(f"singular Jacobian at {where}") from None
        x, r = _line_search(F, x, r, step, where)
        if np.linalg.norm(r) < tol:
            return x, r, it
    raise NoPeriodicGait(f"no convergence at {where}: |r|={np.linalg.norm(r):.2e}")


def _line_search(F: Callable, x, r, step, where: str) -> tuple:
    """x + lam * step for the first lam = 1, 1/2, ... that lowers |F| (or lam < 1e-3), and F there."""
    lam, norm0 = 1.0, np.linalg.norm(r)
    while True:
        try:
            x_new = x + lam * step
            r_new = F(x_new)
            if np.linalg.norm(r_new) < norm0 or lam < 1e-3:
                return x_new, r_new
        except StanceFailure:
            pass
        lam *= 0.5
        if lam < 1e-4:
            raise NoPeriodicGait(f"line search failed at {where}")


def find_periodic_gait(
    rm: ReturnMap,
    beta_td: float,
    delta: float,
    guess: Optional[Sequence[float]] = None,
    tol: float = 1e-11,
    max_iter: int = 30,
    fd_step: float = 1e-7,
) -> PeriodicGait:
    """Newton shooting for the actuated/damped gait at (beta_td, delta); unknowns (v, theta, theta_dot, omega).

    ``guess`` = (v, theta, theta_dot, omega); default is a 1 m/s gait with
    omega such that a crank half-turn lasts one stance.
    """
    rm.require_mirrored("find_periodic_gait")
    beta_td = check_leg_angle(beta_td, "beta_td")
    if not math.isfinite(delta):
        raise ValueError(f"delta must be finite, got {delta!r}")
    if rm.params.conservative:
        raise ValueError("conservative parameter set: use find_conservative_gait (omega is not a parameter)")
    x = np.array(guess if guess is not None else (1.0, -0.02, -0.9, 21.0), dtype=float)

    def F(x):
        return _periodicity_residual(rm, x[0], delta, x[1], x[2], beta_td, x[3])

    x, r, it = newton_shooting(F, x, np.array([1.0, 1.0, 10.0, 20.0]), f"beta={beta_td}, delta={delta}",
                               tol, max_iter, fd_step)
    lo = rm.lift_off(x[0], delta, x[1], x[2], beta_td, x[3])
    return PeriodicGait(
        v=float(x[0]), delta=float(delta), theta=float(x[1]), theta_dot=float(x[2]), beta_td=beta_td,
        beta_lo=float(lo.beta_lo), omega=float(x[3]), step_period=float(lo.duration),
        residual=float(np.linalg.norm(r)), iterations=it,
    )


def find_conservative_gait(
    rm: ReturnMap,
    beta_td: float,
    v: float,
    guess: Optional[Sequence[float]] = None,
    tol: float = 1e-11,
    max_iter: int = 30,
    fd_step: float = 1e-7,
) -> PeriodicGait:
    """Conservative LLS gait at (beta_td, v); unknowns (delta, theta, theta_dot) by Gauss-Newton."""
    beta_td = check_leg_angle(beta_td, "beta_td")
    if not rm.params.conservative:
        raise ValueError("find_conservative_gait needs c = 0 and l_dev = 0")
    x = np.array(guess if guess is not None else (0.1, 0.0, 0.0), dtype=float)

    def F(x):
        return _periodicity_residual(rm, v, x[0], x[1], x[2], beta_td, 0.0)

    r = F(x)
    for it in range(1, max_iter + 1):
        J = np.empty((4, 3))
        for j in range(3):
            dx = np.zeros(3)
            dx[j] = fd_step
            J[:, j] = (F(x + dx) - r) / fd_step
        step = np.linalg.lstsq(J, -r, rcond=None)[0]
        lam = 1.0
        while True:
            try:
                r_new = F(x + lam * step)
                if np.linalg.norm(r_new) < np.linalg.norm(r) or lam < 1e-3:
                    break
            except StanceFailure:
                pass
            lam *= 0.5
            if lam < 1e-4:
                raise NoPeriodicGait(f"line search failed at beta={beta_td}, v={v}")
        x, r = x + lam * step, r_new
        if np.linalg.norm(r) < tol:
            break
    else:
        raise NoPeriodicGait(f"no convergence at beta={beta_td}, v={v}: |r|={np.linalg.norm(r):.2e}")
    lo = rm.lift_off(v, x[0], x[1], x[2], beta_td, 0.0)
    return PeriodicGait(
        v=float(v), delta=float(x[0]), theta=float(x[1]), theta_dot=float(x[2]), beta_td=beta_td,
        beta_lo=float(lo.beta_lo), omega=0.0, step_period=float(lo.duration),
        residual=float(np.linalg.norm(r)), iterations=it,
    )


def continue_branch(grid: Sequence[float], start: int, solve: Callable, unknowns: Callable,
                    guess: Optional[Sequence[float]] = None) -> list:
    """Natural-parameter continuation of ``solve(p, guess)`` over the parameter values ``grid``.

    Solves first at ``grid[start]`` (from ``guess``, else ``solve``'s default), then walks up and down
    the grid; each solve starts from a secant predictor through the ``unknowns`` of the two previous
    results. A branch stops at the first failure (NoPeriodicGait or StanceFailure: a fold or the edge
    of the family), leaving None there and beyond.
    """
    out: list = [None] * len(grid)
    try:
        first = solve(float(grid[start]), guess)
    except (NoPeriodicGait, StanceFailure):
        return out
    out[start] = first
    for direction in (1, -1):
        hist = [(float(grid[start]), unknowns(first))]
        j = start + direction
        while 0 <= j < len(grid):
            pj = float(grid[j])
            if len(hist) >= 2:
                (p1, x1), (p2, x2) = hist[-2], hist[-1]
                pred = x2 + (x2 - x1) * (pj - p2) / (p2 - p1)
            else:
                pred = hist[-1][1]
            try:
                result = solve(pj, pred)
            except (NoPeriodicGait, StanceFailure):
                break
            out[j] = result
            hist.append((pj, unknowns(result)))
            j += direction
    return out


def continue_over_delta(
    rm: ReturnMap,
    beta_td: float,
    deltas: Sequence[float],
    start_delta: float = 0.16,
    guess: Optional[Sequence[float]] = None,
) -> list[Optional[PeriodicGait]]:
    """Natural-parameter continuation along delta at fixed beta_td (None where no gait is found),
    from the grid delta nearest ``start_delta`` (:func:`continue_branch`)."""
    d = np.asarray(deltas, dtype=float)
    return continue_branch(d, int(np.argmin(np.abs(d - start_delta))),
                           lambda delta, x: find_periodic_gait(rm, beta_td, delta, guess=x), _unknowns, guess)


def _unknowns(g: PeriodicGait) -> np.ndarray:
    return np.array([g.v, g.theta, g.theta_dot, g.omega])
