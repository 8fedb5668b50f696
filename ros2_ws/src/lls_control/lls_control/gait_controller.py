"""The host's whole gait controller in one object: what the node graph does, without ROS.

    contact events --> GaitPlanner (leg_angle_planner) --> PlannedTouchdown
                          --> stance_plan_for (crank_controller) --> StancePlan
                          --> swing_plan_for  (swing_controller) --> SwingPlan

The standalone runner and the hardware host loop use :class:`GaitController`;
the nodes wrap the same three pieces one each, so all of them send the board
the same plans for the same events.
"""
from __future__ import annotations

from typing import Dict, List, Tuple

from lls_control.contact_events import LegEvent
from lls_control.gait_planner import GaitPlanner
from lls_control.leg_plans import Plan, StancePlan, SwingPlan
from lls_control.plan_making import StancePlanGains, SwingPlanGains, stance_plan_for, swing_plan_for


class GaitController:
    """Events in, plans out (a stance plan and a swing plan for each planned touch-down)."""

    def __init__(self, planner: GaitPlanner, stance_gains: StancePlanGains = StancePlanGains(),
                 swing_gains: SwingPlanGains = SwingPlanGains()):
        self.planner = planner
        self.stance_gains = stance_gains
        self.swing_gains = swing_gains

    def initial_plans(self) -> Dict[str, Tuple[StancePlan, SwingPlan]]:
        """Step-0 plans of both legs, for the servo's start."""
        return {t.side: (stance_plan_for(t, self.stance_gains), swing_plan_for(t, self.swing_gains))
                for t in self.planner.initial()}

    def on_event(self, event: LegEvent) -> List[Plan]:
        """The plans this event produced (none, or one stance and one swing plan)."""
        target = self.planner.on_event(event)
        if target is None:
            return []
        return [stance_plan_for(target, self.stance_gains), swing_plan_for(target, self.swing_gains)]
