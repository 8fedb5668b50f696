"""The caster-friction sweep (``lls_sim_run friction``): the gait's speed and stance time against the casters' mu."""
from __future__ import annotations

import csv
from pathlib import Path

from .metrics import steady_gait, step_metrics
from .runner import RunConfig, run

COLUMNS = ("friction_coefficient", "mean_speed", "stance_time", "strides", "failed")


def friction_sweep(mus, duration: float, speed: float, design, motors) -> list:
    """One run per friction coefficient: rows of (mu, mean speed, stance time, strides, gait lost)."""
    rows = []
    for mu in mus:
        d = design.replace(casters={"friction_coefficient": mu})
        result = run(RunConfig(speed=speed, duration=duration), d, motors)
        steps = step_metrics(result)
        if result.failed or len(steps) < 6:
            rows.append((mu, float("nan"), float("nan"), len(steps) // 2, True))
            continue
        sg = steady_gait(result, n_steps=min(20, len(steps)))
        # Lost the gait: running on, but at less than half the gait's speed.
        lost = sg.mean_speed < 0.5 * result.gait.speed
        rows.append((mu, sg.mean_speed, sg.step_period, len(steps) // 2, lost))
    return rows


def write_friction_csv(path: Path, rows) -> None:
    """The sweep's rows as ``caster_friction.csv``."""
    path.parent.mkdir(parents=True, exist_ok=True)
    with path.open("w", newline="") as fh:
        writer = csv.writer(fh)
        writer.writerow(COLUMNS)
        writer.writerows(rows)
