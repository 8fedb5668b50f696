"""How fast the MuJoCo robot turns: the largest commanded yaw rate it tracks without a fall, per speed.

``lls_sim_run turn-range`` runs the closed loop at each commanded speed and
yaw rate (both signs): straight for ``step_time`` s, then the yaw-rate step
(the planner follows it at its yaw acceleration limit, lls_control.yaw_rate_command),
for ``duration`` s in all. A run *tracks* the rate if it does not fall and
its steady yaw rate (ground truth, last 20 stances) is within ``tolerance``
of the command. Per speed and sign the largest rate tracked with every
smaller one of the grid tracked too is the robot's range: what
``lls_control/data/turning_limits.csv`` holds (``--write-limits``), the
clamp of the command. The strides a step takes to settle are counted from
the step until the yaw rate over each two strides stays within the tolerance
(at least 0.05 rad/s).

Runs are independent: a local process pool or a Dask cluster (lls_sim.sweep).
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Optional, Sequence

import numpy as np

from ..sweep.checkpoint import CsvCheckpoint
from ..sweep.executor import run_resumable

COLUMNS = ("speed", "yaw_rate", "failed", "failure", "steady_yaw_rate", "path_speed", "settle_strides")
#: the command's clamp in these runs: none the grid reaches
UNCLAMPED = 100.0


@dataclass(frozen=True)
class TurnTrial:
    """One run: commanded speed [m/s] and yaw rate [rad/s] (stepped at ``step_time`` s), robot time [s]."""

    speed: float
    yaw_rate: float
    duration: float = 25.0
    step_time: float = 5.0
    tolerance: float = 0.10


#: the settling band's floor [rad/s]: a stride's own yaw rate swings by about this much in straight running
SETTLE_FLOOR = 0.05


def _settle_strides(log: dict, events: list, step_time: float, yaw_rate: float, tolerance: float) -> float:
    """Strides from the step until the yaw rate over each two strides (left touch-down to the second next)
    stays within the tolerance of the command, or SETTLE_FLOOR where that is larger; NaN if it never does."""
    t_left = [e.time for e in events if e.kind.value == "touchdown" and e.side == "left" and e.time >= step_time]
    yaw = np.interp(t_left, log["t"], log["yaw"])
    rates = (yaw[2:] - yaw[:-2]) / (np.asarray(t_left[2:]) - np.asarray(t_left[:-2]))
    good = np.abs(rates - yaw_rate) <= max(tolerance * abs(yaw_rate), SETTLE_FLOOR)
    if len(good) == 0 or not good[-1]:
        return math.nan
    bad = np.flatnonzero(~good)
    return float(bad[-1] + 1 if len(bad) else 0)


def run_turn_trial(trial: TurnTrial) -> tuple:
    """The CSV row (COLUMNS) of one trial."""
    from lls_control.yaw_rate_command import YawRateLimits

    from .metrics import steady_gait
    from lls_control.controller_config import ControllerConfig
    from .runner import RunConfig, run

    config = ControllerConfig(yaw_rate_limits=YawRateLimits([(1.0, UNCLAMPED)]))
    result = run(RunConfig(speed=trial.speed, duration=trial.duration, yaw_rate_steps=((trial.step_time,
                                                                                         trial.yaw_rate),)),
                 controllers=config)
    steady = steady_gait(result) if not result.failed else None
    rate = steady.yaw_rate if steady else math.nan
    settle = (_settle_strides(result.log, result.events, trial.step_time, trial.yaw_rate, trial.tolerance)
              if steady else math.nan)
    return (trial.speed, trial.yaw_rate, int(result.failed), result.failure, rate,
            steady.path_speed if steady else math.nan, settle)


@dataclass(frozen=True)
class TurnRow:
    speed: float
    yaw_rate: float
    failed: bool
    failure: str
    steady_yaw_rate: float
    path_speed: float
    settle_strides: float

    @classmethod
    def of(cls, row: dict) -> "TurnRow":
        return cls(float(row["speed"]), float(row["yaw_rate"]), bool(int(row["failed"])), row["failure"],
                   float(row["steady_yaw_rate"]), float(row["path_speed"]), float(row["settle_strides"]))

    def tracked(self, tolerance: float = 0.10) -> bool:
        return not self.failed and abs(self.steady_yaw_rate / self.yaw_rate - 1.0) <= tolerance


def turn_sweep(speeds: Sequence[float], yaw_rates: Sequence[float], out_dir, duration: float = 25.0,
               workers: Optional[int] = None, scheduler: Optional[str] = None, progress=None) -> list:
    """Run (or resume) every (speed, +-yaw rate) into ``out_dir``/turn_range.csv; the TurnRows."""
    trials = [TurnTrial(float(v), s * float(r), duration) for v in speeds for s in (1.0, -1.0) for r in yaw_rates]
    checkpoint = CsvCheckpoint(Path(out_dir) / "turn_range.csv", COLUMNS)
    rows = run_resumable(run_turn_trial, [(t,) for t in trials], checkpoint, "turn range", progress, workers,
                         scheduler, unit="run")
    return [TurnRow.of(r) for r in rows]


def largest_tracked(rows: Sequence[TurnRow], speed: float, sign: float) -> float:
    """The largest |yaw rate| at ``speed`` of one sign tracked with every smaller one tracked (0: none)."""
    mine = sorted((r for r in rows if r.speed == speed and r.yaw_rate * sign > 0), key=lambda r: abs(r.yaw_rate))
    best = 0.0
    for r in mine:
        if not r.tracked():
            break
        best = abs(r.yaw_rate)
    return best


def limit_rows(rows: Sequence[TurnRow]) -> list:
    """(speed, max_yaw_rate) per speed: the smaller of the two signs' ranges (the clamp is symmetric)."""
    return [(v, min(largest_tracked(rows, v, 1.0), largest_tracked(rows, v, -1.0)))
            for v in sorted({r.speed for r in rows})]


def write_limits(path, rows: Sequence[TurnRow]) -> None:
    """``lls_control/data/turning_limits.csv`` from a sweep."""
    path = Path(path)
    with path.open("w") as fh:
        fh.write("# The largest |yaw rate| [rad/s] the MuJoCo robot tracked (10 %, no fall) at each commanded\n"
                 "# speed [m/s], both signs, stepped from straight running. Written by:\n"
                 "#   ros2 run lls_sim lls_sim_run turn-range --write-limits (docs/turning.md)\n")
        fh.write("speed,max_yaw_rate\n")
        for v, r in limit_rows(rows):
            fh.write(f"{v!r},{r!r}\n")


def rigid_tightest(speeds: Sequence[float]) -> list:
    """(speed, left, right) [rad/s]: the rigid-body model's fastest steady turn each way about the gait
    table's gait at each speed (lls_sim.rigid_body.turning.turning_branch), up to 3 rad/s."""
    from lls_control.gait_table import GaitTable

    from ..rigid_body.traverse import traverse_map
    from ..rigid_body.turning import straight_guess, turning_branch

    rm, table, out = traverse_map(), GaitTable.default(), []
    for v in speeds:
        g = table.lookup(v)
        ends = [turning_branch(rm, g.beta_des_td, g.speed, sign * 0.01, max_yaw=3.0 * 2 * g.step_period,
                               straight=straight_guess(g)).tightest.yaw_rate for sign in (1.0, -1.0)]
        out.append((float(v), ends[0], -ends[1]))
    return out


def turn_range_figure(rows: Sequence[TurnRow], rigid: Sequence[tuple], path) -> Path:
    """The robot's tracked range per speed and sign against the rigid-body model's tightest turns."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    speeds = sorted({r.speed for r in rows})
    fig, ax = plt.subplots(figsize=(7, 4.2))
    for sign, label, marker in ((1.0, "left (+)", "o"), (-1.0, "right (-)", "s")):
        ax.plot(speeds, [largest_tracked(rows, v, sign) for v in speeds], marker=marker, label=f"MuJoCo robot, {label}")
    ax.plot([r[0] for r in rigid], [r[1] for r in rigid], "k--", label="rigid-body model, left")
    ax.plot([r[0] for r in rigid], [r[2] for r in rigid], "k:", label="rigid-body model, right")
    fails = [r for r in rows if r.failed]
    ax.scatter([r.speed for r in fails], [abs(r.yaw_rate) for r in fails], marker="x", color="red", label="fell")
    ax.set_xlabel("commanded speed [m/s]")
    ax.set_ylabel("largest yaw rate tracked [rad/s]")
    ax.set_title("How fast the robot turns (10 % tracking, no fall)")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path
