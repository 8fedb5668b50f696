"""The stride-level speed loop: which gait-table speed makes the robot run at the commanded speed.

The gait table is the rigid-body LLS model's (lls_sim.rigid_body): the robot
with its distributed mass, casters and finite-rod cranks runs a few per cent
slower than the table's gait (0.93 m/s on the 1.0 m/s gait). The loop learns
that ratio from the leg odometry's estimate, never from ground truth:

    s_n = v_table(stance n) / v_est(stance n)          (what the robot gave, per stance)
    scale <- scale + ki (mean of s over the last stride - scale)     (each stance)
    v_table = v_command * scale                        (the gait planned for the next stance)

so it is an integral loop on the speed error with the table as feed-forward.
The scale is the product of a feed-forward ratio measured on the MuJoCo
robot at each speed (``SpeedLoopParams.feedforward``, interpolated at the
command: 1.14 at 0.6 m/s, 1.08-1.09 from 1.0 m/s, docs/speed_range.md) and the
correction the loop learns: a speed step is followed at once through both,
and what the robot at hand differs by is learnt over a few strides.
Averaging over a stride (a left and a right stance) removes the left/right
alternation. While the gait changes (a ramp after a command step) and for
``settle_stances`` after, the loop learns nothing: the robot's speed lags
the table's then, and integrating that lag winds the loop up (measured: a
1.0 -> 0.7 m/s step then undershot into a stall).

Commands outside ``[low, high]`` are clamped (and said so, once per episode, by
the caller); NaN and infinities are rejected and counted, and the last speed
is kept.
"""
from __future__ import annotations

import functools
import math
from dataclasses import dataclass, field
from enum import Enum
from typing import Dict, Optional, Tuple

import numpy as np

from lls_control.csv_tables import packaged, read_rows, write_rows
from lls_control.knobs import knob

FEEDFORWARD_COLUMNS = ("speed", "ratio")


@functools.lru_cache(maxsize=1)
def measured_feedforward() -> Tuple[Tuple[float, float], ...]:
    """The ratio of the rigid-body table's speed to the MuJoCo robot's at each commanded speed, as the loop
    learnt it on the robot: ``lls_control/data/speed_feedforward.csv``, with the command that remakes it."""
    with packaged("speed_feedforward.csv") as path:
        return tuple((v, r) for v, r in read_rows(path, FEEDFORWARD_COLUMNS, "speed feed-forward table"))


def write_feedforward(path, points, comment: str) -> None:
    """((speed, ratio), ...) as the feed-forward table, after ``comment`` (its '#' lines)."""
    write_rows(path, FEEDFORWARD_COLUMNS, [(f"{v:g}", f"{r:.3f}") for v, r in points], comment)


#: A change of the table speed [m/s] from one stance to the next above this is a change of gait (the
#: loop's own corrections are a few mm/s).
GAIT_CHANGE = 0.002


class CommandOutcome(str, Enum):
    ACCEPTED = "accepted"
    CLAMPED = "clamped"
    REJECTED = "rejected"


@dataclass(frozen=True)
class SpeedLoopParams:
    """low, high [m/s]: the commanded range; ki in (0, 1]: the loop gain per stance (0 disables the loop);
    max_scale_error: |correction - 1| is kept below it (a wrong estimate cannot run the gait off the table);
    settle_stances: the first stances of a run, and those after each change of the table speed,
    teach nothing (the robot settles from its start state or lags the new gait); feedforward: ((speed [m/s], ratio), ...) by increasing speed, the
    ratio expected at each commanded speed (interpolated, held beyond the ends; the MuJoCo robot's,
    measured with this loop: data/speed_feedforward.csv, :func:`measured_feedforward`); max_lead [m/s]: the gait moves towards a new
    command only while the robot's last stride is within this of the speed the gait in force should
    give (a ramp the robot can follow: a gait that left the robot behind in a deceleration stalled it)."""

    low: float = knob(0.6, 'slowest speed command: /cmd_vel below is clamped [m/s]', 0.01, 10.0)
    high: float = knob(1.4, 'fastest speed command: /cmd_vel above is clamped [m/s]', 0.01, 10.0)
    ki: float = knob(0.05, 'stride-level speed loop gain per stance on the odometry\'s speed; 0: open loop (the gait table alone)', 0.0, 1.0)
    max_scale_error: float = 0.3
    settle_stances: int = 8
    max_lead: float = 0.08
    feedforward: Tuple[Tuple[float, float], ...] = field(default_factory=measured_feedforward)

    def __post_init__(self) -> None:
        if not (math.isfinite(self.low) and math.isfinite(self.high) and 0.0 < self.low < self.high):
            raise ValueError(f"SpeedLoopParams: need 0 < low < high m/s, got low = {self.low!r}, high = {self.high!r}")
        if not (math.isfinite(self.ki) and 0.0 <= self.ki <= 1.0):
            raise ValueError(f"SpeedLoopParams.ki must be in [0, 1], got {self.ki!r}")
        if not (math.isfinite(self.max_scale_error) and 0.0 < self.max_scale_error < 1.0):
            raise ValueError(f"SpeedLoopParams.max_scale_error must be in (0, 1), got {self.max_scale_error!r}")
        if not (math.isfinite(self.max_lead) and self.max_lead > 0.0):
            raise ValueError(f"SpeedLoopParams.max_lead must be > 0 m/s, got {self.max_lead!r}")
        if not (isinstance(self.settle_stances, int) and self.settle_stances >= 0):
            raise ValueError(f"SpeedLoopParams.settle_stances must be an integer >= 0, got {self.settle_stances!r}")
        points = tuple((float(v), float(r)) for v, r in self.feedforward)
        object.__setattr__(self, "feedforward", points)
        speeds = [v for v, _ in points]
        if (not points or not all(math.isfinite(v) and math.isfinite(r) and 0.5 <= r <= 2.0 for v, r in points)
                or any(b <= a for a, b in zip(speeds, speeds[1:]))):
            raise ValueError(f"SpeedLoopParams.feedforward must be (speed, ratio) pairs by strictly increasing "
                             f"speed with ratios in [0.5, 2], got {self.feedforward!r}")

    def feedforward_ratio(self, speed: float) -> float:
        """The feed-forward ratio at ``speed`` (linear between the points, held beyond them)."""
        speeds, ratios = zip(*self.feedforward)
        return float(np.interp(speed, speeds, ratios))

    def robot_speed(self, table_speed: float, correction: float = 1.0) -> float:
        """The robot speed v that the table's gait at ``table_speed`` gives: v ff(v) correction = table speed."""
        speed = table_speed / correction
        for _ in range(5):                 # by fixed point: ff is nearly flat
            speed = table_speed / (self.feedforward_ratio(speed) * correction)
        return speed


class SpeedRegulator:
    """Commanded speed -> gait-table speed, corrected per stance from the odometry's stance speeds."""

    def __init__(self, commanded: float, params: SpeedLoopParams = SpeedLoopParams()):
        self.params = params
        self.commanded = min(max(float(commanded), params.low), params.high)
        self.correction = 1.0
        self.rejected = 0
        self._table_speed: Dict[int, float] = {}
        self._ratios: list = []
        self._speeds: list = []
        self._learn_from = params.settle_stances
        self._last_planned: Optional[float] = None

    def command(self, speed: float) -> CommandOutcome:
        """A new speed command [m/s]: clamped to the range, or rejected (NaN, inf) keeping the last one."""
        value = float(speed)
        if not math.isfinite(value):
            self.rejected += 1
            return CommandOutcome.REJECTED
        clamped = min(max(value, self.params.low), self.params.high)
        self.commanded = clamped
        return CommandOutcome.ACCEPTED if clamped == value else CommandOutcome.CLAMPED

    @property
    def scale(self) -> float:
        """table speed / commanded speed: the feed-forward ratio at the command times the learnt correction."""
        return self.params.feedforward_ratio(self.commanded) * self.correction

    def stride_speed(self) -> Optional[float]:
        """The odometry's mean speed over the last stride (two stances) [m/s], if both were estimated."""
        return sum(self._speeds) / 2.0 if len(self._speeds) == 2 else None

    def table_speed(self) -> float:
        """The gait-table speed that should give the commanded speed."""
        return self.table_speed_for(self.commanded)

    def table_speed_for(self, robot_speed: float) -> float:
        """The gait-table speed that should give ``robot_speed`` [m/s] (the feed-forward ratio there times
        the learnt correction)."""
        return robot_speed * self.params.feedforward_ratio(robot_speed) * self.correction

    def expected_speed(self, table_speed: float) -> float:
        """The robot speed the table's gait at ``table_speed`` should give (the ratio at that speed)."""
        return self.params.robot_speed(table_speed, self.correction)

    def lagging(self, table_speed: float) -> bool:
        """True while the robot's last stride is more than max_lead off the speed the gait at
        ``table_speed`` should give: the gait should not move on then."""
        measured = self.stride_speed()
        return measured is not None and abs(measured - self.expected_speed(table_speed)) > self.params.max_lead

    def planned(self, step_index: int, table_speed: float) -> None:
        """Stance ``step_index`` runs the table's gait at ``table_speed`` (what its estimate is compared to)."""
        table_speed = float(table_speed)
        if self._last_planned is not None and abs(table_speed - self._last_planned) > GAIT_CHANGE:
            self._learn_from = max(self._learn_from, step_index + self.params.settle_stances)
        self._last_planned = table_speed
        self._table_speed[step_index] = table_speed

    def hold_learning(self, step_index: int) -> None:
        """Stance ``step_index`` is not on a table gait (a planned brake's): learn nothing from it, nor
        from the settle stances after it."""
        self._learn_from = max(self._learn_from, step_index + self.params.settle_stances)

    def on_stance(self, step_index: int, speed: Optional[float]) -> None:
        """The odometry's mean speed [m/s] of stance ``step_index`` (None: no estimate, nothing learnt)."""
        table = self._table_speed.pop(step_index, None)
        for old in [k for k in self._table_speed if k < step_index]:
            del self._table_speed[old]
        valid = speed is not None and speed > 0.0 and math.isfinite(speed)
        self._speeds = (self._speeds + [speed])[-2:] if valid else []
        if step_index < self._learn_from or table is None or not valid:
            self._ratios.clear()
            return
        self._ratios = (self._ratios + [table / speed])[-2:]
        if len(self._ratios) < 2 or self.params.ki == 0.0:
            return
        observed = sum(self._ratios) / 2.0 / self.params.feedforward_ratio(self.stride_speed())
        bound = self.params.max_scale_error
        self.correction += self.params.ki * (observed - self.correction)
        self.correction = min(max(self.correction, 1.0 - bound), 1.0 + bound)
