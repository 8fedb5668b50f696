"""The Monte Carlo of the basin of stability: many perturbations per speed, both models, at scale.

Per commanded speed, ``trials`` perturbations (a third each lateral, yaw, speed;
sizes and phases random, reproducible from the seed) are applied to the MuJoCo
robot (lls_sim.basin.mujoco_trial) and to the rigid-body model
(lls_sim.basin.rigid_trial). Trials are independent tasks on the local pool or a
Dask cluster (lls_sim.sweep); rows go to ``basin.csv`` as they come, and an
interrupted run resumes from it. The probability of recovery against the size
is fitted per speed, kind and model with a logistic curve
P(s) = 1 / (1 + exp((s - s50) / w)), by maximum likelihood; the size recovered
95 % of the time is s50 - w ln 19.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Optional, Sequence

import numpy as np

from ..sweep.checkpoint import CsvCheckpoint
from ..sweep.executor import run_resumable
from .perturbation import KINDS, Perturbation, sample

COLUMNS = ("speed", "kind", "size", "phase", "seed", "mujoco", "reason", "rigid")
#: What is fitted and tabled: the speed steps split by sign (pushing forward and backward differ).
GROUPS = ("lateral", "yaw", "speed +", "speed -")


def basin_trial(speed: float, perturbation: Perturbation, seed: int) -> tuple:
    """One CSV row: the perturbation applied to both models."""
    from .mujoco_trial import TrialSpec, run_trial
    from .rigid_trial import RigidTrialSpec, rigid_trial

    robot = run_trial(TrialSpec(speed, perturbation, seed))
    rigid = rigid_trial(RigidTrialSpec(speed, perturbation))
    return (speed, perturbation.kind, perturbation.size, perturbation.phase, seed, int(robot.recovered),
            robot.reason, int(bool(rigid)))


def tasks(speeds: Sequence[float], trials: int, seed: int = 0) -> list:
    """The argument tuples of the trials, the same for the same arguments (a checkpoint's keys)."""
    per_kind = int(math.ceil(trials / len(KINDS)))
    out = []
    for i, speed in enumerate(speeds):
        for j, kind in enumerate(KINDS):
            for p in sample(kind, per_kind, seed * 1000 + 10 * i + j):
                out.append((float(speed), p, seed))
    return out


@dataclass(frozen=True)
class Row:
    speed: float
    kind: str
    size: float
    phase: float
    mujoco: bool
    reason: str
    rigid: bool

    @classmethod
    def of(cls, r: dict) -> "Row":
        return cls(float(r["speed"]), r["kind"], float(r["size"]), float(r["phase"]), bool(int(r["mujoco"])),
                   r["reason"], bool(int(r["rigid"])))

    @property
    def group(self) -> str:
        if self.kind != "speed":
            return self.kind
        return "speed +" if self.size >= 0.0 else "speed -"


def monte_carlo(speeds: Sequence[float], trials: int, out_dir, workers: Optional[int] = None,
                scheduler: Optional[str] = None, progress=None, seed: int = 0) -> list:
    """Run (or resume) the Monte Carlo into ``out_dir``/basin.csv; its Rows."""
    args = tasks(speeds, trials, seed)
    checkpoint = CsvCheckpoint(Path(out_dir) / "basin.csv", COLUMNS)
    rows = run_resumable(basin_trial, args, checkpoint, "basin", progress, workers, scheduler, unit="trial")
    return [Row.of(row) for row in rows]


def fit_logistic(sizes: np.ndarray, recovered: np.ndarray) -> tuple:
    """(s50, w) of P(s) = 1 / (1 + exp((s - s50) / w)) by maximum likelihood (sizes >= 0)."""
    from scipy.optimize import minimize

    s = np.asarray(sizes, float)
    y = np.asarray(recovered, float)
    if y.all():
        return math.inf, 1.0
    if not y.any():
        return -math.inf, 1.0
    scale = float(s.max()) or 1.0

    def nll(params):
        s50, log_w = params
        z = (s / scale - s50) / math.exp(log_w)
        log_p = -np.logaddexp(0.0, z)            # log P(recovered)
        log_q = -np.logaddexp(0.0, -z)           # log P(fell)
        return -float(np.sum(y * log_p + (1 - y) * log_q))

    best = minimize(nll, x0=[0.5, math.log(0.1)], method="Nelder-Mead",
                    options={"xatol": 1e-6, "fatol": 1e-9, "maxiter": 4000})
    s50, log_w = best.x
    return s50 * scale, math.exp(log_w) * scale


def limit_95(rows: Sequence[Row], speed: float, group: str, model: str) -> float:
    """The size recovered 95 % of the time (from the logistic fit; inf if nothing failed, 0 if below the range)."""
    mine = [r for r in rows if r.speed == speed and r.group == group]
    if len(mine) < 5:
        return math.nan
    sizes = np.array([abs(r.size) for r in mine])
    ok = np.array([getattr(r, model) for r in mine])
    s50, w = fit_logistic(sizes, ok)
    if not math.isfinite(s50):
        return math.inf if s50 > 0 else 0.0
    return max(0.0, s50 - w * math.log(19.0))


def table_lines(rows: Sequence[Row]) -> list:
    """A markdown table: the size recovered 95 % of the time, per speed, kind and model."""
    from .perturbation import UNITS

    speeds = sorted({r.speed for r in rows})
    head = "| speed [m/s] | " + " | ".join(f"{g} [{UNITS[g.split()[0]]}] MuJoCo / rigid" for g in GROUPS) + " |"
    lines = [head, "| --- |" + " --- |" * len(GROUPS)]

    def fmt(x):
        return "> range" if math.isinf(x) else f"{x:.3g}"

    for v in speeds:
        cells = [f"{fmt(limit_95(rows, v, g, 'mujoco'))} / {fmt(limit_95(rows, v, g, 'rigid'))}" for g in GROUPS]
        lines.append(f"| {v:g} | " + " | ".join(cells) + " |")
    return lines
