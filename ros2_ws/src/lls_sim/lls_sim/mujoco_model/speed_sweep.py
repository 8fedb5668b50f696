"""The robot across its speed range: one closed-loop run per commanded speed and gain set.

``lls_sim_run speeds`` (``ros2 run lls_sim lls_sim_run speeds``) runs the MuJoCo
robot for ``--duration`` at each commanded speed, with the robot's gains
(scheduled by speed, lls_control.leg_angle_planner.GainSchedule) and with the
paper's fixed (0.18, -0.02), both with the speed loop closed on the leg
odometry (never on ground truth). Each run gives, from ground truth, the mean
speed of its last 40 stances and whether and when it fell; and the loop's
learnt ratio. The rows go to ``speed_range.csv`` as they come (an
interrupted sweep resumes from it) and the figure ``speed_range.png`` shows
mean speed against command, the falls marked.

Runs are independent, so they go to a local process pool, or to a Dask
cluster with ``--scheduler`` (lls_sim.sweep).
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Optional, Sequence

from lls_control.leg_angle_planner import PlannerParams

from ..sweep.checkpoint import CsvCheckpoint
from ..sweep.executor import run_resumable

#: The gain sets a sweep can compare (the robot's schedule, the paper's fixed gains).
GAIN_SETS = ("robot", "paper")
COLUMNS = ("commanded", "gains", "duration", "seed", "failed", "failure", "t_end", "mean_speed", "strides",
           "loop_ratio")


@dataclass(frozen=True)
class SpeedTrial:
    """One run: commanded speed [m/s], gain set (GAIN_SETS), robot time [s], seed of the sensor noise."""

    commanded: float
    gains: str = "robot"
    duration: float = 60.0
    seed: int = 0

    def __post_init__(self) -> None:
        if self.gains not in GAIN_SETS:
            raise ValueError(f"gains must be one of {GAIN_SETS}, got {self.gains!r}")


def controllers_for(gains: str):
    """The runner's ControllerConfig of a gain set."""
    from lls_control.controller_config import ControllerConfig

    return ControllerConfig() if gains == "robot" else ControllerConfig(planner=PlannerParams())


def run_speed_trial(trial: SpeedTrial) -> tuple:
    """The CSV row (COLUMNS after 'task') of one trial."""
    from .metrics import steady_gait, step_metrics
    from .runner import RunConfig, run

    result = run(RunConfig(speed=trial.commanded, duration=trial.duration, seed=trial.seed),
                 controllers=controllers_for(trial.gains))
    steps = step_metrics(result)
    mean = steady_gait(result, min(40, len(steps))).mean_speed if len(steps) >= 4 else math.nan
    return (trial.commanded, trial.gains, trial.duration, trial.seed, int(result.failed), result.failure,
            round(float(result.log["t"][-1]), 3), mean, len(steps) // 2, result.speed_ratio)


@dataclass(frozen=True)
class SpeedRow:
    commanded: float
    gains: str
    failed: bool
    failure: str
    t_end: float
    mean_speed: float
    strides: int
    loop_ratio: float

    @classmethod
    def of(cls, row: dict) -> "SpeedRow":
        return cls(float(row["commanded"]), row["gains"], bool(int(row["failed"])), row["failure"],
                   float(row["t_end"]), float(row["mean_speed"]), int(row["strides"]), float(row["loop_ratio"]))

    @property
    def error(self) -> float:
        """Mean speed / command - 1."""
        return self.mean_speed / self.commanded - 1.0


def speed_sweep(speeds: Sequence[float], gains: Sequence[str], duration: float, out_dir,
                workers: Optional[int] = None, scheduler: Optional[str] = None, progress=None,
                seed: int = 0) -> list:
    """Run (or resume) the sweep into ``out_dir``/speed_range.csv; the SpeedRows, by gain set and speed."""
    trials = [SpeedTrial(float(v), g, float(duration), seed) for g in gains for v in speeds]
    checkpoint = CsvCheckpoint(Path(out_dir) / "speed_range.csv", COLUMNS)
    rows = run_resumable(run_speed_trial, [(t,) for t in trials], checkpoint, "speed range", progress, workers,
                         scheduler, unit="run")
    return [SpeedRow.of(row) for row in rows]


def summary_lines(rows: Sequence[SpeedRow]) -> list:
    """The bar's figures per gain set: speeds run without a fall, the worst error of those."""
    lines = []
    for g in sorted({r.gains for r in rows}, key=GAIN_SETS.index):
        mine = sorted((r for r in rows if r.gains == g), key=lambda r: r.commanded)
        ok = [r for r in mine if not r.failed]
        worst = max((abs(r.error) for r in ok), default=math.nan)
        fell = ", ".join(f"{r.commanded:g} (at {r.t_end:.1f} s)" for r in mine if r.failed) or "none"
        lines.append(f"{g} gains: {len(ok)} of {len(mine)} speeds without a fall, worst |mean speed / "
                     f"command - 1| of those {100 * worst:.2f} %; fell: {fell}")
    return lines


def write_learnt_feedforward(path, rows, duration: float, speeds) -> None:
    """The loop ratios learnt with the robot's gains (runs that did not fall) as the speed loop's
    feed-forward table (lls_control.speed_regulator.measured_feedforward reads it)."""
    from lls_control.speed_regulator import write_feedforward

    points = sorted((r.commanded, r.loop_ratio) for r in rows if r.gains == "robot" and not r.failed)
    if not points:
        raise ValueError("no run with the robot's gains finished: nothing to write")
    command = ("ros2 run lls_sim lls_sim_run speeds --gains robot --duration "
               f"{duration:g} --speeds {' '.join(f'{v:g}' for v in speeds)} --write-feedforward FILE")
    write_feedforward(path, points, "The ratio of the rigid-body gait table's speed to the MuJoCo robot's at each "
                      "commanded speed [m/s],\nas the speed loop learnt it (docs/speed_range.md). The speed "
                      "loop's feed-forward\n(lls_control.speed_regulator). Written by:\n  " + command)
