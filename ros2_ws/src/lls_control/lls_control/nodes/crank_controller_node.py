"""``crank_controller`` node: the stance-phase crank controller (eq. 1), as plans for the board.

``ros2 run lls_control crank_controller``

For each planned touch-down on ``/touchdown_targets`` it sends the board's
leg servo the :class:`lls_control.leg_plans.StancePlan` of that stance on
``/crank_controller/stance_plan`` (lls_msgs_py/StancePlan): omega and the
crank phase of eq. (1) from the gait table at the planned speed (or the
``omega`` parameter), with the crank PD and the reset fraction. The board
turns the crank at omega from the leg's touch-down and resets it in the
swing after (lls_control.crank_servo, run by lls_control.leg_servo).
The gains are tunable while it runs (``ros2 param set /crank_controller kp 7.0``):
the next stance plan carries them.
"""
from __future__ import annotations

from lls_control.crank_servo import CrankGains
from lls_control.nodes.conversions import plan_to_msg
from lls_control.nodes.node_main import run_node
from lls_control.nodes.parameters import ParamSpec
from lls_control.nodes.plan_source_node import COMMON_PARAMETERS, PlanSourceNode  # noqa: F401 (YAML)
from lls_control.plan_making import StancePlanGains, stance_plan_for
from lls_msgs_py.msg import StancePlan

# Defaults are the core's (CrankGains), so the node and the standalone runner agree.
PARAMETERS = (
    ParamSpec('kp', CrankGains.kp, 'crank PD stiffness [N m/rad]', 0.001, 1000.0, read_only=False),
    ParamSpec('kd', CrankGains.kd, 'crank PD damping [N m s/rad]', 0.0, 100.0, read_only=False),
    ParamSpec('omega', 0.0, 'crank speed in stance [rad/s]; 0: from the gait table', 0.0, 200.0,
              read_only=False),
    ParamSpec('reset_fraction', CrankGains.reset_fraction, 'part of the swing used to reset the crank',
              0.01, 1.0, read_only=False),
)


class CrankControllerNode(PlanSourceNode):
    def __init__(self):
        super().__init__('crank_controller', 'stance_plan', StancePlan, PARAMETERS)
        self.retune()

    def retune(self, _names=()) -> None:
        """The gains of the plans from now on (at start, and after ``ros2 param set``)."""
        self.gains = StancePlanGains(self.p['kp'], self.p['kd'], self.p['reset_fraction'], self.p['omega'])

    def plan_msg(self, target, stamp):
        return plan_to_msg(stance_plan_for(target, self.gains), stamp)


def main(args=None) -> int:
    return run_node(CrankControllerNode, 'crank_controller', args)


if __name__ == '__main__':
    raise SystemExit(main())
