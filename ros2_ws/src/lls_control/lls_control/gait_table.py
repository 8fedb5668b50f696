"""Speed -> periodic gait table, loaded by the leg-angle planner and the crank controller.

The CSV (``lls_control/data/gait_table.csv``) is written by
``lls_analysis table`` (lls_sim.rigid_body.gait_table_builder): a header row,
then one periodic gait of the rigid-body LLS model per row, columns in the
order of :class:`GaitPoint`, SI units and radians (conventions in
:mod:`lls_control.conventions`).  Rows are sorted by increasing speed.
"""
from __future__ import annotations

import csv
import math
from dataclasses import dataclass, fields
from pathlib import Path
from typing import Sequence

import numpy as np

from lls_control.csv_tables import packaged, read_rows


@dataclass(frozen=True)
class GaitPoint:
    """One periodic gait, at touch-down of a left stance.

    speed [m/s] (touch-down speed v), beta_des_td / beta_des_lo [rad] (eq. 4),
    omega [rad/s] and phase_td [rad] of the crank (eq. 1), step_period [s]
    (one stance = half a stride), delta, theta [rad], theta_dot [rad/s] (the
    touch-down state) and max_eig (largest non-trivial eigenvalue magnitude of
    the step map with the paper's gains; < 1 is stable).
    """

    speed: float
    beta_des_td: float
    beta_des_lo: float
    omega: float
    phase_td: float
    step_period: float
    delta: float
    theta: float
    theta_dot: float
    max_eig: float


COLUMNS: tuple[str, ...] = tuple(f.name for f in fields(GaitPoint))


class GaitTable:
    """Linear interpolation in a table of periodic gaits indexed by speed."""

    def __init__(self, points: Sequence[GaitPoint]):
        if len(points) == 0:
            raise ValueError("GaitTable needs at least one gait point, got an empty table")
        pts = sorted(points, key=lambda p: p.speed)
        speeds = np.array([p.speed for p in pts], dtype=float)
        if not np.all(np.isfinite(speeds)):
            raise ValueError(f"GaitTable speeds must be finite, got {speeds.tolist()}")
        if np.any(np.diff(speeds) <= 0.0):
            raise ValueError(f"GaitTable speeds must be strictly increasing, got {speeds.tolist()}")
        self._points = tuple(pts)
        self._speeds = speeds
        self._values = np.array([[getattr(p, c) for c in COLUMNS] for p in pts], dtype=float)

    @classmethod
    def from_csv(cls, path) -> "GaitTable":
        """Read a table written by ``lls_analysis table`` (header row + one row per gait)."""
        return cls([GaitPoint(*row) for row in read_rows(path, COLUMNS, "gait table")])

    @classmethod
    def default(cls) -> "GaitTable":
        """The table shipped with the package, ``lls_control/data/gait_table.csv``."""
        with packaged("gait_table.csv") as path:
            return cls.from_csv(path)

    @property
    def points(self) -> tuple[GaitPoint, ...]:
        return self._points

    @property
    def speed_range(self) -> tuple[float, float]:
        return float(self._speeds[0]), float(self._speeds[-1])

    def lookup(self, speed: float) -> GaitPoint:
        """Gait at ``speed`` [m/s], linearly interpolated column by column."""
        s = float(speed)
        lo, hi = self.speed_range
        if not math.isfinite(s) or s < lo or s > hi:
            raise ValueError(f"speed {speed!r} m/s is outside the gait table's range [{lo}, {hi}] m/s")
        row = [float(np.interp(s, self._speeds, self._values[:, j])) for j in range(len(COLUMNS))]
        row[0] = s
        return GaitPoint(*row)

    def speed_at_beta(self, beta_td: float) -> float:
        """The speed [m/s] of the table's gait with beta_des^TD = ``beta_td`` (ValueError outside the table)."""
        betas = self._values[:, COLUMNS.index("beta_des_td")]
        if not (math.isfinite(beta_td) and betas.min() <= beta_td <= betas.max()):
            raise ValueError(f"beta_des^TD {beta_td!r} rad is outside the gait table's "
                             f"[{betas.min():.3f}, {betas.max():.3f}] rad")
        order = np.argsort(betas)
        return float(np.interp(float(beta_td), betas[order], self._speeds[order]))

    def theta_at_beta(self, beta_td: float) -> float:
        """The touch-down yaw theta [rad] of the table's gait with beta_des^TD = ``beta_td`` (interpolated,
        held beyond the table): the periodic gait's body swing, for the leg odometry without a gyro."""
        betas = self._values[:, COLUMNS.index("beta_des_td")]
        thetas = self._values[:, COLUMNS.index("theta")]
        order = np.argsort(betas)
        return float(np.interp(float(beta_td), betas[order], thetas[order]))

    def to_csv(self, path) -> None:
        """Write the table (the format :meth:`from_csv` reads)."""
        write_gait_csv(path, self._points)


def write_gait_csv(path, points: Sequence[GaitPoint]) -> None:
    """Write gait points as CSV: header row of :data:`COLUMNS`, then one row per gait."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    with path.open("w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(COLUMNS)
        for p in sorted(points, key=lambda q: q.speed):
            w.writerow([repr(float(getattr(p, c))) for c in COLUMNS])
