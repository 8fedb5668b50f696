"""The stride-level planner of the host: speed command -> gait, events -> touch-down plans (eqs. 2-4).

:class:`GaitPlanner` is the pure core of the ``leg_angle_planner`` node and
of every host loop. At each contact event it feeds the
:class:`~lls_control.leg_angle_planner.LegAnglePlanner` (eq. 2 with c3 from
eq. 4) and returns the :class:`PlannedTouchdown` it produced: the next
touch-down angle of one leg, with the crank motion of eq. (1) (omega and its
phase) from the gait table at the speed latched at that touch-down.

Speed: the commanded speed is followed at touch-downs, as a ramp of at most
``max_speed_change`` per stance (an abrupt change of omega and beta_des
makes the robot stumble). Without a gait table (a fixed gait) the speed
command is ignored.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Optional

from lls_control.contact_events import EventKind, LegEvent
from lls_control.gait_table import GaitPoint, GaitTable
from lls_control.leg_angle_law import c3_coefficient
from lls_control.leg_angle_planner import LegAnglePlanner, PlannerParams


@dataclass(frozen=True)
class PlannedTouchdown:
    """The plan of one leg's stance ``step_index`` (the TouchdownTarget message's content).

    beta [rad]: the touch-down leg angle; hip_angle [rad]: the hip joint angle
    realising it; beta_des_td, beta_des_lo [rad], omega [rad/s], crank_phase_td
    [rad], stance_duration [s]: the gait at the latched speed; c1, c2, c3: the
    gains of eq. (2) used.
    """

    side: str
    step_index: int
    beta: float
    hip_angle: float
    beta_des_td: float
    beta_des_lo: float
    omega: float
    crank_phase_td: float
    stance_duration: float
    c1: float
    c2: float
    c3: float


class GaitPlanner:
    """Gait table + leg-angle law: one PlannedTouchdown per touch-down, for the other leg."""

    def __init__(self, gait: GaitPoint, params: PlannerParams = PlannerParams(),
                 table: Optional[GaitTable] = None, max_speed_change: float = 0.01):
        if not max_speed_change > 0.0:
            raise ValueError(f"max_speed_change must be > 0 m/s, got {max_speed_change!r}")
        self.table = table
        self.gait = gait
        self.commanded = gait.speed
        self.max_speed_change = float(max_speed_change)
        self.params = params
        self.law = LegAnglePlanner(gait.beta_des_td, gait.beta_des_lo, params)
        self.started = False

    @classmethod
    def at_speed(cls, table: GaitTable, speed: float, params: PlannerParams = PlannerParams(),
                 max_speed_change: float = 0.01) -> "GaitPlanner":
        """Start on the table's gait at ``speed`` (ValueError outside the table)."""
        lo, hi = table.speed_range
        if not lo <= speed <= hi:
            raise ValueError(f"speed {speed:g} m/s is outside the gait table [{lo:.3f}, {hi:.3f}] m/s")
        return cls(table.lookup(speed), params, table, max_speed_change)

    def command_speed(self, speed: float) -> None:
        """New commanded forward speed [m/s] (clamped to the table), followed from the next touch-down."""
        self.commanded = float(speed)

    def _follow_command(self) -> None:
        if self.table is None:
            return
        lo, hi = self.table.speed_range
        target = self.table.lookup(min(max(self.commanded, lo), hi)).speed
        step = self.max_speed_change
        speed = self.gait.speed + min(max(target - self.gait.speed, -step), step)
        if speed != self.gait.speed:
            self.gait = self.table.lookup(speed)
            self.law.set_desired(self.gait.beta_des_td, self.gait.beta_des_lo)

    def c3(self) -> float:
        return c3_coefficient(self.params.gains, self.gait.beta_des_td, self.gait.beta_des_lo)

    def _planned(self, target) -> PlannedTouchdown:
        g = self.gait
        return PlannedTouchdown(target.side, target.step_index, target.beta, target.hip_angle,
                                g.beta_des_td, g.beta_des_lo, g.omega, g.phase_td, g.step_period,
                                self.params.gains.c1, self.params.gains.c2, self.c3())

    def initial(self) -> tuple:
        """The step-0 plans of both legs (the initial gait)."""
        return tuple(self._planned(self.law.target(side)) for side in ("left", "right"))

    def on_event(self, event: LegEvent) -> Optional[PlannedTouchdown]:
        """Feed one contact event; the plan it produced, if any."""
        if event.kind == EventKind.TOUCHDOWN:
            self._follow_command()
        if not self.started:
            # The first stance (step 0) began before the host did: no touch-down event for it.
            self.started = True
            if event.kind == EventKind.LIFTOFF:
                self.law.start(event.side, self.gait.beta_des_td, event.step_index)
        target = self.law.on_event(event)
        return None if target is None else self._planned(target)
