"""Speed steps: how many strides the robot takes to settle after a step of the speed command.

``lls_sim_run steps`` (``ros2 run lls_sim lls_sim_run steps``) runs the MuJoCo
robot at a start speed, steps the command by +-0.3 m/s at ``--at`` seconds
and measures, from ground truth, the mean speed of every stride (two
stances) after the step. It settles at the first stride from which every
stride's speed is within 2 % of the new command (the steady-state bar of the
speed loop). The rows go to ``speed_steps.csv`` as they come (an
interrupted sweep resumes from it) and ``speed_steps.png`` shows each
step's stride speeds against the strides since the step.

Runs are independent, so they go to a local process pool, or to a Dask
cluster with ``--scheduler`` (lls_sim.sweep).
"""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Optional, Sequence

from ..sweep.checkpoint import CsvCheckpoint
from ..sweep.executor import run_resumable

#: The +-0.3 m/s steps measured by default: up and down, at both ends of the range and in its middle.
DEFAULT_STEPS = ((1.0, 1.3), (1.3, 1.0), (1.1, 1.4), (1.4, 1.1), (0.7, 1.0), (1.0, 0.7), (0.6, 0.9), (0.9, 0.6))

#: The band a stride's speed must stay in, relative to the new command.
SETTLE_BAND = 0.02

COLUMNS = ("start", "target", "t_step", "after", "seed", "failed", "failure", "t_end", "settled", "stride_speeds")


@dataclass(frozen=True)
class StepTrial:
    """One run: start and new command [m/s], the step's time and the robot time after it [s], the noise seed."""

    start: float
    target: float
    t_step: float = 8.0
    after: float = 14.0
    seed: int = 0


def stride_speeds(steps, t_step: float) -> list:
    """The ground-truth mean speed [m/s] of each stride (two consecutive stances) that starts after ``t_step``
    (``steps``: lls_sim.mujoco_model.metrics.StepMetrics, in order)."""
    after = [s for s in steps if s.t_td > t_step]
    return [(a.mean_speed * a.stance_time + b.mean_speed * b.stance_time) / (a.stance_time + b.stance_time)
            for a, b in zip(after[::2], after[1::2])]


def strides_to_settle(speeds: Sequence[float], target: float, band: float = SETTLE_BAND) -> Optional[int]:
    """The first stride index from which every stride's speed is within ``band`` of ``target``; None if the
    last one is not (or there are none)."""
    settled = None
    for i in range(len(speeds) - 1, -1, -1):
        if abs(speeds[i] / target - 1.0) >= band:
            break
        settled = i
    return settled


def run_step_trial(trial: StepTrial) -> tuple:
    """The CSV row (COLUMNS) of one trial."""
    from .metrics import step_metrics
    from .runner import RunConfig, run

    result = run(RunConfig(speed=trial.start, duration=trial.t_step + trial.after, seed=trial.seed,
                           speed_steps=((trial.t_step, trial.target),)))
    speeds = stride_speeds(step_metrics(result), trial.t_step)
    settled = None if result.failed else strides_to_settle(speeds, trial.target)
    return (trial.start, trial.target, trial.t_step, trial.after, trial.seed, int(result.failed), result.failure,
            round(float(result.log["t"][-1]), 3), "" if settled is None else settled,
            " ".join(f"{v:.4f}" for v in speeds))


@dataclass(frozen=True)
class StepRow:
    start: float
    target: float
    failed: bool
    failure: str
    t_end: float
    settled: Optional[int]
    speeds: tuple

    @classmethod
    def of(cls, row: dict) -> "StepRow":
        settled = int(row["settled"]) if row["settled"] not in ("", None) else None
        speeds = tuple(float(v) for v in row["stride_speeds"].split())
        return cls(float(row["start"]), float(row["target"]), bool(int(row["failed"])), row["failure"],
                   float(row["t_end"]), settled, speeds)

    @property
    def label(self) -> str:
        return f"{self.start:g} -> {self.target:g} m/s"


def step_sweep(steps: Sequence[tuple], t_step: float, after: float, out_dir, workers: Optional[int] = None,
               scheduler: Optional[str] = None, progress=None, seed: int = 0) -> list:
    """Run (or resume) the steps into ``out_dir``/speed_steps.csv; the StepRows, in the order given."""
    trials = [StepTrial(float(a), float(b), float(t_step), float(after), seed) for a, b in steps]
    checkpoint = CsvCheckpoint(Path(out_dir) / "speed_steps.csv", COLUMNS)
    rows = run_resumable(run_step_trial, [(t,) for t in trials], checkpoint, "speed steps", progress, workers,
                         scheduler, unit="run")
    return [StepRow.of(row) for row in rows]


def summary_lines(rows: Sequence[StepRow], bar: int = 10) -> list:
    """One line per step, then the bar's count."""
    lines = []
    for r in rows:
        if r.failed:
            lines.append(f"{r.label}: FELL at {r.t_end:.1f} s ({r.failure})")
        elif r.settled is None:
            lines.append(f"{r.label}: not settled within {len(r.speeds)} strides")
        else:
            lines.append(f"{r.label}: settled after {r.settled} strides")
    met = sum(1 for r in rows if r.settled is not None and r.settled <= bar)
    fell = sum(1 for r in rows if r.failed)
    lines.append(f"{met} of {len(rows)} steps settled within {bar} strides (+-{100 * SETTLE_BAND:g} %); "
                 f"{fell} fell")
    return lines

