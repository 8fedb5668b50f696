"""``swing_controller`` node: hip PD recirculation in swing, free hip in stance.

``ros2 run lls_control swing_controller``

For each leg a :class:`lls_control.swing_controller.SwingController`: free
hip (zero impedance) in stance; in swing a PD on a minimum-jerk reference
from the lift-off angle to the planner's touch-down hip angle
(``/touchdown_targets``). Publishes ``/swing_controller/joint_commands``
(left_hip, right_hip), one per tick.
"""
from __future__ import annotations

from lls_control.nodes.conversions import SIDE_OF_LEG
from lls_control.nodes.leg_controller_node import COMMON_PARAMETERS, SIDES, LegControllerNode  # noqa: F401 (YAML)
from lls_control.nodes.node_main import run_node
from lls_control.nodes.parameters import ParamSpec
from lls_control.swing_controller import SwingController, SwingGains

# Defaults are the core's (SwingGains), so the node and the standalone runner agree.
PARAMETERS = (
    ParamSpec('kp', SwingGains.kp, 'hip PD stiffness in swing [N m/rad]', 0.001, 1000.0),
    ParamSpec('kd', SwingGains.kd, 'hip PD damping in swing [N m s/rad]', 0.0, 100.0),
    ParamSpec('inertia_feedforward', SwingGains.inertia_feedforward,
              'leg inertia for the feed-forward [kg m^2]', 0.0, 1.0),
    ParamSpec('recirculation_fraction', SwingGains.recirculation_fraction,
              'part of the swing used to reach the target', 0.01, 1.0),
    ParamSpec('min_recirculation_time', SwingGains.min_recirculation_time,
              'shortest recirculation [s]', 0.001, 1.0),
)


class SwingControllerNode(LegControllerNode):
    def __init__(self):
        super().__init__('swing_controller', PARAMETERS)
        self.gains = SwingGains(**{k: self.p[k] for k in (
            'kp', 'kd', 'inertia_feedforward', 'recirculation_fraction', 'min_recirculation_time')})

    def make_legs(self, t, joints, contacts, plans):
        return {side: SwingController(side, plans[side].hip_target, plans[side].stance_duration,
                                      self.gains, in_stance=contacts[side], start_time=t,
                                      hip_angle_now=joints[f'{side}_hip'][0])
                for side in SIDES}

    def leg_event(self, event, joints) -> None:
        self.legs[event.side].on_event(event)

    def apply_plan(self, plan, t) -> None:
        self.legs[SIDE_OF_LEG[plan.leg]].set_target(plan.hip_target, t)


def main(args=None) -> int:
    return run_node(SwingControllerNode, 'swing_controller', args)


if __name__ == '__main__':
    raise SystemExit(main())
