"""Parallel sweeps: the gait surface over (beta_des, delta) (Fig. 6) and the COP map (Fig. 4).

Rows of a grid are independent continuation problems, so they are spread
over the CPU cores with a process pool, or over a Dask cluster given its
scheduler's address (lls_sim.sweep.executor). Progress goes to stderr: a
tqdm bar with an ETA on a terminal, one summary line per sweep elsewhere (a
log).
"""
from __future__ import annotations

import sys
from dataclasses import dataclass
from typing import Callable, Optional, Sequence

import numpy as np

from lls_control.leg_angle_law import LegAngleGains

from ..sweep.executor import run_tasks

from .params import ADOPTED_CONVENTIONS, SECTION_IV_A, LLSParams, ModelConventions, cockroach_conservative
from .periodic_gait import NoPeriodicGait, PeriodicGait, continue_over_delta, find_conservative_gait
from .return_map import ReturnMap, StanceFailure
from .stability import nontrivial_eigenvalues, stance_jacobian, step_jacobian

#: order of the per-gait quantities stored in a surface
GAIT_FIELDS = ("v", "theta", "theta_dot", "omega", "beta_lo", "step_period")


def check_grid(name: str, values: Sequence[float]) -> np.ndarray:
    """A 1-D grid as an array; ValueError naming the grid if it is empty or not finite."""
    arr = np.asarray(values, dtype=float).ravel()
    if arr.size == 0:
        raise ValueError(f"grid {name} is empty")
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"grid {name} has non-finite values: {arr.tolist()}")
    return arr


def _run_rows(func: Callable, args: list, workers: Optional[int], label: str, progress,
              scheduler: Optional[str] = None) -> list:
    """The rows of a sweep, on the local pool or a Dask scheduler (lls_sim.sweep.executor)."""
    return run_tasks(func, args, workers, label, progress, scheduler, unit="row")


# ---------------------------------------------------------------- gait surface (Fig. 6)
@dataclass
class GaitSurface:
    """Periodic gaits and their stance Jacobians on a (beta_des, delta) grid; NaN where none was found."""

    betas: np.ndarray
    deltas: np.ndarray
    gaits: np.ndarray  # (nb, nd, len(GAIT_FIELDS))
    jacobians: np.ndarray  # (nb, nd, 5, 6) stance Jacobians (see stability.stance_jacobian)

    def field(self, name: str) -> np.ndarray:
        return self.gaits[:, :, GAIT_FIELDS.index(name)]

    @property
    def found(self) -> np.ndarray:
        return np.isfinite(self.gaits[:, :, 0])

    def gait(self, i: int, j: int) -> PeriodicGait:
        g = dict(zip(GAIT_FIELDS, self.gaits[i, j]))
        return PeriodicGait(delta=float(self.deltas[j]), beta_td=float(self.betas[i]), residual=0.0, iterations=0,
                            **{k: float(x) for k, x in g.items()})

    def omega_speed_slope(self) -> np.ndarray:
        """d omega / d v along beta at fixed delta: the slope of omega(speed) in a gait table built at
        fixed delta (gait_table_builder), i.e. what a crank that re-reads omega from the table commands."""
        om, v = self.field("omega"), self.field("v")
        with np.errstate(invalid="ignore", divide="ignore"):
            return np.gradient(om, self.betas, axis=0) / np.gradient(v, self.betas, axis=0)

    def max_eigenvalues(self, gains: Optional[LegAngleGains] = LegAngleGains(), omega_policy: str = "fixed") -> np.ndarray:
        """Max non-trivial |eigenvalue| per gait; omega_policy 'fixed' or 'speed' (re-read omega(v))."""
        if omega_policy not in ("fixed", "speed"):
            raise ValueError(f"omega_policy must be 'fixed' or 'speed', got {omega_policy!r}")
        slope = self.omega_speed_slope() if omega_policy == "speed" else np.zeros(self.found.shape)
        return batched_max_eigenvalues(self.jacobians, gains, slope)


def batched_max_eigenvalues(jacobians: np.ndarray, gains: Optional[LegAngleGains], slope) -> np.ndarray:
    """Vectorised stability.step_jacobian + nontrivial_eigenvalues over an array of stance Jacobians.

    ``jacobians`` (..., 5, 6); returns max non-trivial |eigenvalue| (...), NaN where undefined.
    """
    D = np.asarray(jacobians, dtype=float)
    shape = D.shape[:-2]
    D = D.reshape(-1, 5, 6)
    s = np.broadcast_to(np.asarray(slope, dtype=float), shape).reshape(-1)
    Dx = D[:, :, :5].copy()
    Dx[:, :, 0] += s[:, None] * D[:, :, 5]
    J = np.zeros((D.shape[0], 5, 5))
    J[:, :4, :] = Dx[:, :4, :]
    if gains is None:
        keep = [0, 1, 3]
    else:
        J[:, 4, :] = gains.c2 * Dx[:, 4, :]
        J[:, 4, 4] += gains.c1
        keep = [0, 1, 3, 4]
    Jr = J[:, keep][:, :, keep]
    ok = np.all(np.isfinite(Jr), axis=(1, 2))
    out = np.full(D.shape[0], np.nan)
    if ok.any():
        out[ok] = np.max(np.abs(np.linalg.eigvals(Jr[ok])), axis=1)
    return out.reshape(shape)


def _surface_row(params: LLSParams, conv: ModelConventions, beta: float, deltas: np.ndarray, step):
    """One beta row of the surface: gaits by continuation along delta, and their stance Jacobians."""
    rm = ReturnMap(params, conv, step=step)
    gaits = np.full((len(deltas), len(GAIT_FIELDS)), np.nan)
    jacs = np.full((len(deltas), 5, 6), np.nan)
    for j, g in enumerate(continue_over_delta(rm, beta, deltas, start_delta=0.16)):
        if g is None:
            continue
        gaits[j] = [getattr(g, f) for f in GAIT_FIELDS]
        try:
            jacs[j] = stance_jacobian(rm, g)
        except StanceFailure:
            pass
    return gaits, jacs


def compute_gait_surface(
    betas: Sequence[float],
    deltas: Sequence[float],
    params: LLSParams = SECTION_IV_A,
    conventions: ModelConventions = ADOPTED_CONVENTIONS,
    step: Optional[float] = None,
    workers: Optional[int] = None,
    progress=sys.stderr,
    scheduler: Optional[str] = None,
) -> GaitSurface:
    """Periodic gaits over the grid (continuation along delta from delta ~ 0.16 in each beta row)."""
    b = check_grid("betas", betas)
    d = check_grid("deltas", deltas)
    rows = _run_rows(_surface_row, [(params, conventions, float(x), d, step) for x in b],
                     workers, "gait surface", progress, scheduler)
    return GaitSurface(b, d, np.stack([r[0] for r in rows]), np.stack([r[1] for r in rows]))


# ---------------------------------------------------------------- COP map (Fig. 4)
@dataclass
class CopMap:
    """Max non-unity |eigenvalue| of conservative cockroach-scale gaits over fixed COP locations."""

    d1s: np.ndarray  # lateral COP of the LEFT stance, paper sign (negative = left of the COM)
    d2s: np.ndarray  # fore-aft COP (negative = behind)
    max_eig: np.ndarray  # (n_d2, n_d1)
    v: float
    beta: float


def _cop_params(d1: float, d2: float) -> tuple[LLSParams, ModelConventions]:
    conv = ModelConventions(hip_side="stance" if d1 <= 0.0 else "opposite")
    return cockroach_conservative(abs(d1), d2), conv


def _cop_row(d2: float, d1s: np.ndarray, v: float, beta: float, step: float) -> np.ndarray:
    """One row (fixed d2) of the COP map, continued from the symmetric gait at d1 = 0."""
    out = np.full(len(d1s), np.nan)
    p0, c0 = _cop_params(0.0, 0.0)
    rm0 = ReturnMap(p0, c0, step=step)
    # symmetric point-mass-like gait at d = 0: scan delta for the periodicity sign change
    ds = np.linspace(-0.3, 1.0, 53)
    res = []
    for dl in ds:
        try:
            res.append(rm0.lift_off(v, dl, 0.0, 0.0, beta, 0.0).mirrored[1] - dl)
        except StanceFailure:
            res.append(np.nan)
    res = np.array(res)
    idx = [i for i in range(len(ds) - 1) if np.isfinite(res[i]) and np.isfinite(res[i + 1]) and res[i] * res[i + 1] < 0]
    if not idx:
        return out
    x = np.array([ds[idx[0]], 0.0, 0.0])
    # continue from (0, 0) to (0, d2) in steps of at most 0.25 mm
    x = _continue_cop(x, (0.0, 0.0), (0.0, d2), v, beta, step)
    if x is None:
        return out
    x_center = x
    j0 = int(np.argmin(np.abs(d1s)))
    for order in (range(j0, len(d1s)), range(j0 - 1, -1, -1)):
        x = x_center.copy()
        d1_prev = 0.0
        for j in order:
            x = _continue_cop(x, (d1_prev, d2), (float(d1s[j]), d2), v, beta, step)
            if x is None:
                break
            d1_prev = float(d1s[j])
            p, c = _cop_params(d1_prev, d2)
            rm = ReturnMap(p, c, step=step)
            try:
                g = find_conservative_gait(rm, beta, v, guess=x)
                J = step_jacobian(stance_jacobian(rm, g), None)
                out[j] = nontrivial_eigenvalues(J, controlled=False, conservative=True).max_abs
            except (NoPeriodicGait, StanceFailure):
                break
    return out


def _continue_cop(x, start, end, v, beta, step, max_step=2.5e-4):
    """Continue a conservative gait (delta, theta, theta_dot) from COP ``start`` to ``end``; None if lost."""
    dist = float(np.hypot(end[0] - start[0], end[1] - start[1]))
    n = max(1, int(np.ceil(dist / max_step)))
    x = np.asarray(x, dtype=float)
    for s in np.linspace(0.0, 1.0, n + 1)[1:]:
        d1 = start[0] + s * (end[0] - start[0])
        d2 = start[1] + s * (end[1] - start[1])
        p, c = _cop_params(d1, d2)
        try:
            g = find_conservative_gait(ReturnMap(p, c, step=step), beta, v, guess=x)
        except (NoPeriodicGait, StanceFailure):
            return None
        x = np.array([g.delta, g.theta, g.theta_dot])
    return x


def compute_cop_map(
    d1s: Sequence[float],
    d2s: Sequence[float],
    v: float = 0.5,
    beta: float = 1.0,
    step: Optional[float] = None,
    workers: Optional[int] = None,
    progress=sys.stderr,
    scheduler: Optional[str] = None,
) -> CopMap:
    """Fig. 4: conservative LLS at cockroach scale (Table I), fixed COP at each grid point."""
    a = check_grid("d1s", d1s)
    b = check_grid("d2s", d2s)
    rows = _run_rows(_cop_row, [(float(d2), a, v, beta, step) for d2 in b],
                     workers, "COP map", progress, scheduler)
    return CopMap(a, b, np.stack(rows), v, beta)
