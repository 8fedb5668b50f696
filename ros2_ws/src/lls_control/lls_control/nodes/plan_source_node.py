"""What the crank and swing controller nodes share: planned touch-downs in, the board's plans out.

Each subscribes to the leg-angle planner's ``/touchdown_targets``
(lls_msgs_py/TouchdownTarget, transient-local: the initial plans reach a
node that starts late), turns every target into its plan for the board's
leg servo with a pure core (lls_control.plan_making), and publishes it on
``/<node>/<plan topic>``, stamped with the event it was made from. The plan
of stance n+1 thus leaves at the touch-down of stance n, a whole stance
before it is needed; the board never waits for it (a late plan is replaced
by the last one and counted there).

The latest plan of each leg is re-sent every ``resend_period`` (0.1 s, steady
clock): a lost message is repaired, a bridge that starts late gets the plans,
and the bridge hears that the node is alive (it safe-stops the robot when a
source is silent for its ``source_timeout``). A re-sent plan is the same
plan: the servo ignores it.
"""
from __future__ import annotations

from typing import Dict

from rclpy.clock import Clock, ClockType
from rclpy.node import Node

from lls_control.nodes.conversions import planned_touchdown_of
from lls_control.nodes.parameters import LiveTuning, ParamSpec, declare_parameters, enable_live_tuning
from lls_control.nodes.qos import PLAN_QOS
from lls_msgs_py.msg import TouchdownTarget

COMMON_PARAMETERS = (
    ParamSpec('resend_period', 0.1, 're-send the latest plan of each leg after this [s]', 0.005, 10.0),
)


class PlanSourceNode(Node):
    """Base class: subscribe to the targets, publish and re-send one plan per target."""

    def __init__(self, name: str, topic: str, msg_type, parameters):
        super().__init__(name)
        specs = COMMON_PARAMETERS + tuple(parameters)
        self.p = declare_parameters(self, specs)
        self.latest: Dict[int, object] = {}
        self.pub = self.create_publisher(msg_type, f'~/{topic}', PLAN_QOS)
        self.create_subscription(TouchdownTarget, 'touchdown_targets', self.on_target, PLAN_QOS)
        self.create_timer(self.p['resend_period'], self.resend, clock=Clock(clock_type=ClockType.STEADY_TIME))
        enable_live_tuning(self, LiveTuning(specs, self.p, self.retune))

    def retune(self, names) -> None:
        """Tunables changed (``names``, already in ``self.p``): rebuild what the plans are made with."""
        raise NotImplementedError

    def plan_msg(self, target, stamp):
        """The plan message for one PlannedTouchdown (subclasses)."""
        raise NotImplementedError

    def on_target(self, msg: TouchdownTarget) -> None:
        try:
            out = self.plan_msg(planned_touchdown_of(msg), msg.header.stamp)
        except ValueError as err:       # a target the board would refuse: say so, keep the last plan
            self.get_logger().error(f'no plan for {msg.step_index}: {err}', throttle_duration_sec=1.0)
            return
        self.latest[out.leg] = out
        self.pub.publish(out)

    def resend(self) -> None:
        for out in self.latest.values():
            self.pub.publish(out)
