"""Planned braking: the first part of a step down in three stances planned through the rigid-body model.

The rigid-body LLS model itself takes a -0.3 m/s step in 3-4 stances (lls_sim.rigid_body.speed_step_plan:
both inputs of each stance, the touch-down angle beta^TD and eq. (1)'s crank rate omega, chosen by
shooting through its stance map). The MuJoCo robot does not follow such a plan to the end: at the
same inputs its own gait bounces more, and it undershoots and rings (docs/speed_range.md). It does
follow the first part of one. So a step down far enough starts with three stances of a plan from the
gait in force to the gait for a speed part of the way down, ``fraction`` of the step above the
command; then the transition of :mod:`lls_control.speed_transition` takes the robot the rest of the
way, closed on the leg odometry.

The plans come from a table, ``lls_control/data/brake_plans.csv``, written by ``lls_analysis
brake-table``: one plan per (from, to) pair of gait-table speeds on a regular grid of the start speed
and the drop, read here by bilinear interpolation.

While the plan runs, eq. (2) tracks it: with the plan's touch-down and lift-off angles p^TD, p^LO,

    beta_{n+1}^TD = p_{n+1}^TD + o^TD + c1 (beta_n^TD - p_n^TD - o^TD) + c2 (beta_{n-1}^LO - p_{n-1}^LO - o^LO)

where (o^TD, o^LO) are the robot's offsets from the plan's start gait at its first touch-down (its
angles on the gait it runs are not the rigid model's). For a plan that holds one gait this is eq. (2)
with eq. (4)'s c3 (a test).
"""
from __future__ import annotations

import csv
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Optional

import numpy as np

from lls_control.csv_tables import packaged, read_rows
from lls_control.knobs import knob

#: Stances in a brake plan.
STANCES = 3
#: How far [m/s] outside the grid a lookup is still taken as on its edge (the rounding of from - to).
_EDGE = 1e-9
#: The CSV's columns: the plan's start and end gait-table speeds [m/s], then per stance k = 0..2 its
#: touch-down angle [rad], its predicted lift-off angle [rad], its crank rate [rad/s] and its duration [s].
COLUMNS: tuple = ("from_speed", "to_speed") + tuple(
    f"{name}{k}" for name in ("beta_td", "beta_lo", "omega", "duration") for k in range(STANCES))


@dataclass(frozen=True)
class BrakeParams:
    """enabled: a step down of the command starts with a planned brake; fraction in (0, 1): the brake's
    target is the robot speed this fraction of the step above the command; min_step [m/s] > 0: smaller
    steps down are left to the transition alone.

    Measured on the MuJoCo robot (docs/speed_range.md): with 0.35 every -0.3 m/s step from 0.9-1.4 m/s
    settles in 6-10 strides; 0.3 let 1.1 -> 0.8 slip once in 18 runs, 0.4-0.5 took up to 11-12. A
    0.1 m/s step with the brake rang for 10-16 strides (6 without), hence min_step 0.15."""

    enabled: bool = knob(True, 'a step down of /cmd_vel starts with three stances planned through the rigid-body model (lls_control.brake_plan), then the transition')
    fraction: float = knob(0.35, 'the planned brake aims at the speed this fraction of the step above the command [1]', 0.01, 0.99)
    min_step: float = knob(0.15, 'smaller steps down than this are left to the transition alone [m/s]', 0.001, 10.0)

    def __post_init__(self) -> None:
        if not (math.isfinite(self.fraction) and 0.0 < self.fraction < 1.0):
            raise ValueError(f"BrakeParams.fraction must be in (0, 1), got {self.fraction!r}")
        if not (math.isfinite(self.min_step) and self.min_step > 0.0):
            raise ValueError(f"BrakeParams.min_step must be > 0 m/s, got {self.min_step!r}")

    def target_speed(self, command: float, robot_speed: float) -> float:
        """The robot speed [m/s] the brake aims at, slowing from ``robot_speed`` to ``command``."""
        return command + self.fraction * (robot_speed - command)


@dataclass(frozen=True)
class BrakePlan:
    """Three stances from the table's gait at ``from_speed`` to its gait at ``to_speed`` (table speeds)."""

    from_speed: float
    to_speed: float
    beta_td: tuple
    beta_lo: tuple
    omega: tuple
    duration: tuple

    def row(self) -> list:
        return [self.from_speed, self.to_speed, *self.beta_td, *self.beta_lo, *self.omega, *self.duration]

    @classmethod
    def from_row(cls, values) -> "BrakePlan":
        v = [float(x) for x in values]
        n = STANCES
        return cls(v[0], v[1], tuple(v[2:2 + n]), tuple(v[2 + n:2 + 2 * n]), tuple(v[2 + 2 * n:2 + 3 * n]),
                   tuple(v[2 + 3 * n:2 + 4 * n]))


class BrakePlanTable:
    """Brake plans on a regular grid of (start speed, drop), by bilinear interpolation."""

    def __init__(self, plans):
        plans = list(plans)
        starts = np.unique([p.from_speed for p in plans])
        drops = np.unique(np.round([p.from_speed - p.to_speed for p in plans], 9))
        if len(starts) < 2 or len(drops) < 2 or len(plans) != len(starts) * len(drops):
            raise ValueError(f"BrakePlanTable needs a full grid of at least 2 x 2 (start, drop) plans, got "
                             f"{len(plans)} plans on {len(starts)} starts x {len(drops)} drops")
        self._starts, self._drops = starts, drops
        self._values = np.zeros((len(starts), len(drops), len(COLUMNS) - 2))
        for p in plans:
            i = int(np.argmin(abs(starts - p.from_speed)))
            j = int(np.argmin(abs(drops - (p.from_speed - p.to_speed))))
            self._values[i, j] = p.row()[2:]

    @property
    def start_range(self) -> tuple:
        return float(self._starts[0]), float(self._starts[-1])

    @property
    def drop_range(self) -> tuple:
        return float(self._drops[0]), float(self._drops[-1])

    def lookup(self, from_speed: float, to_speed: float) -> Optional[BrakePlan]:
        """The plan from ``from_speed`` to ``to_speed`` (table speeds [m/s]), or None outside the grid."""
        drop = from_speed - to_speed
        (s0, s1), (d0, d1) = self.start_range, self.drop_range
        if not (math.isfinite(from_speed) and math.isfinite(drop) and s0 - _EDGE <= from_speed <= s1 + _EDGE
                and d0 - _EDGE <= drop <= d1 + _EDGE):
            return None
        from_speed, drop = min(max(from_speed, s0), s1), min(max(drop, d0), d1)
        to_speed = from_speed - drop
        i, fi = _cell(self._starts, from_speed)
        j, fj = _cell(self._drops, drop)
        v = self._values
        row = ((1 - fi) * (1 - fj) * v[i, j] + fi * (1 - fj) * v[i + 1, j] + (1 - fi) * fj * v[i, j + 1]
               + fi * fj * v[i + 1, j + 1])
        return BrakePlan.from_row([from_speed, to_speed, *row])

    @classmethod
    def from_csv(cls, path) -> "BrakePlanTable":
        """Read the plans written by ``lls_analysis brake-table``."""
        return cls(BrakePlan.from_row(row) for row in read_rows(path, COLUMNS, "brake plan"))

    @classmethod
    def default(cls) -> "BrakePlanTable":
        """The table shipped with the package, ``lls_control/data/brake_plans.csv``."""
        with packaged("brake_plans.csv") as path:
            return cls.from_csv(path)


def write_brake_csv(path, plans) -> None:
    """Write brake plans (the format :meth:`BrakePlanTable.from_csv` reads)."""
    with Path(path).open("w", newline="") as fh:
        fh.write("# brake plans through the rigid-body model (lls_analysis brake-table); SI units, radians\n")
        w = csv.writer(fh)
        w.writerow(COLUMNS)
        for p in plans:
            w.writerow([f"{x:.6g}" for x in p.row()])


def _cell(grid: np.ndarray, x: float) -> tuple:
    i = min(int(np.searchsorted(grid, x, side="right")) - 1, len(grid) - 2)
    return i, (x - grid[i]) / (grid[i + 1] - grid[i])


class PlannedBrake:
    """Runs one brake plan: the crank rate and duration of each planned stance, and the touch-down
    angles of eq. (2) tracking the plan. Index k = 0..2 is the plan's stance k; the stance under way
    when the brake starts (-1) and the one after the plan (3) are those of the start and end gaits."""

    def __init__(self, plan: BrakePlan, start_td: float, start_lo: float, end_td: float, end_lo: float):
        self.plan = plan
        self._td = (start_td, *plan.beta_td, end_td)
        self._lo = (start_lo, *plan.beta_lo, end_lo)
        self._next = 0
        self._offsets: Optional[tuple] = None

    @property
    def done(self) -> bool:
        """True once the stance after the plan (on the end gait) has been planned."""
        return self._next > STANCES

    @property
    def in_plan(self) -> bool:
        """True while the next stance to plan is one of the plan's."""
        return self._next < STANCES

    def crank(self) -> tuple:
        """(omega [rad/s], duration [s]) of the next planned stance (only while :attr:`in_plan`)."""
        return self.plan.omega[self._next], self.plan.duration[self._next]

    def touchdown_angle(self, beta_td: float, beta_lo: float, c1: float, c2: float) -> float:
        """The next stance's touch-down angle [rad], from the touch-down angle of the stance that just began
        and the lift-off angle before it (what eq. (2) takes); advances to the next stance."""
        k, k_lo = self._next, max(self._next - 1, 0)
        if self._offsets is None:
            self._offsets = (beta_td - self._td[k], beta_lo - self._lo[k_lo])
        o_td, o_lo = self._offsets
        beta = self._td[k + 1] + o_td + c1 * (beta_td - self._td[k] - o_td) + c2 * (beta_lo - self._lo[k_lo] - o_lo)
        self._next = k + 1
        return beta
