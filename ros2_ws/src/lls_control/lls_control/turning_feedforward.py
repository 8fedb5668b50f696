"""The steer that turns the runner at a commanded yaw rate: the rigid-body model's turning gaits, linearised.

The CSV (``lls_control/data/turning_gains.csv``) is written by ``lls_analysis turn``
(lls_sim.rigid_body.turning): for each gait of the gait table, the steer's slope
d steer / d yaw rate [rad per rad/s] of the rigid-body model's steady turns about
that straight gait (the legs land at beta_td + steer left, beta_td - steer right,
lls_control.heading_hold). The planner's feed-forward is that slope times the yaw
rate; the heading hold on its moving reference takes up the rest. On the MuJoCo
robot at 1.0 m/s, 0.5 rad/s took -0.09 rad of steer and the slope gives -0.095
(docs/turning.md); the rigid model's own turn at 0.5 rad/s needs -0.135 there, as
its branch bends towards its end (0.72 rad/s).
"""
from __future__ import annotations

import math
from typing import Sequence

import numpy as np

from lls_control.csv_tables import packaged, read_rows, write_rows

COLUMNS = ("speed", "steer_per_yaw_rate")


class TurningFeedforward:
    """steer = slope(speed) * yaw rate, the slope interpolated in speed (held beyond the table)."""

    def __init__(self, rows: Sequence[Sequence[float]]):
        rows = sorted((float(v), float(k)) for v, k in rows)
        if not rows:
            raise ValueError("TurningFeedforward needs at least one (speed, steer_per_yaw_rate) row")
        speeds = np.array([r[0] for r in rows])
        slopes = np.array([r[1] for r in rows])
        if not (np.all(np.isfinite(speeds)) and np.all(np.isfinite(slopes))):
            raise ValueError("TurningFeedforward rows must be finite numbers")
        if np.any(np.diff(speeds) <= 0.0):
            raise ValueError(f"TurningFeedforward speeds must be strictly increasing, got {speeds.tolist()}")
        self._speeds, self._slopes = speeds, slopes

    @classmethod
    def from_csv(cls, path) -> "TurningFeedforward":
        return cls(read_rows(path, COLUMNS, "turning feed-forward table"))

    @classmethod
    def default(cls) -> "TurningFeedforward":
        """The table shipped with the package, ``lls_control/data/turning_gains.csv``."""
        with packaged("turning_gains.csv") as path:
            return cls.from_csv(path)

    @classmethod
    def none(cls) -> "TurningFeedforward":
        """No feed-forward (the heading hold alone turns the robot)."""
        return cls([(1.0, 0.0)])

    def slope(self, speed: float) -> float:
        """d steer / d yaw rate [rad per rad/s] at the gait's (table) speed [m/s]."""
        return float(np.interp(float(speed), self._speeds, self._slopes))

    def steer(self, speed: float, yaw_rate: float) -> float:
        """The feed-forward steer [rad] (+: the left leg lands wider, a right turn) for ``yaw_rate`` [rad/s]."""
        if not (math.isfinite(speed) and math.isfinite(yaw_rate)):
            raise ValueError(f"speed and yaw_rate must be finite, got {speed!r}, {yaw_rate!r}")
        return self.slope(speed) * float(yaw_rate)


def write_turning_csv(path, rows: Sequence[Sequence[float]], comment: str = "") -> None:
    """Write the table (the format :meth:`TurningFeedforward.from_csv` reads)."""
    write_rows(path, COLUMNS, [[repr(float(speed)), repr(float(slope))] for speed, slope in sorted(rows)], comment)
