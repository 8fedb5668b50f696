"""``swing_controller`` node: swing (hip) control, as plans for the board.

``ros2 run lls_control swing_controller``

For each planned touch-down on ``/touchdown_targets`` it sends the board's
leg servo the :class:`lls_control.leg_plans.SwingPlan` of the swing before
it on ``/swing_controller/swing_plan`` (lls_msgs_py/SwingPlan): the hip
angle to reach (eqs. 2-4, from the leg-angle planner), the hip PD, its
inertia feed-forward and the recirculation fraction. The board recirculates
the hip from the leg's lift-off on a minimum-jerk profile and holds it until
touch-down (lls_control.hip_servo, run by lls_control.leg_servo).
The gains are tunable while it runs (``ros2 param set``): the next swing plan
carries them.
"""
from __future__ import annotations

from lls_control.nodes.conversions import plan_to_msg
from lls_control.nodes.node_main import run_node
from lls_control.nodes.parameters import ParamSpec
from lls_control.nodes.plan_source_node import COMMON_PARAMETERS, PlanSourceNode  # noqa: F401 (YAML)
from lls_control.plan_making import SwingPlanGains, swing_plan_for
from lls_control.hip_servo import SwingGains
from lls_msgs_py.msg import SwingPlan

PARAMETERS = (
    ParamSpec('kp', SwingGains.kp, 'hip PD stiffness in swing [N m/rad]', 0.001, 1000.0, read_only=False),
    ParamSpec('kd', SwingGains.kd, 'hip PD damping in swing [N m s/rad]', 0.0, 100.0, read_only=False),
    ParamSpec('inertia_feedforward', SwingGains.inertia_feedforward,
              'hip inertia feed-forward on the profile\'s acceleration [kg m^2]', 0.0, 1.0, read_only=False),
    ParamSpec('recirculation_fraction', SwingGains.recirculation_fraction,
              'part of the swing used to reach the touch-down angle', 0.01, 1.0, read_only=False),
)


class SwingControllerNode(PlanSourceNode):
    def __init__(self):
        super().__init__('swing_controller', 'swing_plan', SwingPlan, PARAMETERS)
        self.retune()

    def retune(self, _names=()) -> None:
        """The gains of the plans from now on (at start, and after ``ros2 param set``)."""
        self.gains = SwingPlanGains(self.p['kp'], self.p['kd'], self.p['inertia_feedforward'],
                                    self.p['recirculation_fraction'])

    def plan_msg(self, target, stamp):
        return plan_to_msg(swing_plan_for(target, self.gains), stamp)


def main(args=None) -> int:
    return run_node(SwingControllerNode, 'swing_controller', args)


if __name__ == '__main__':
    raise SystemExit(main())
