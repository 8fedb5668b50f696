"""``contact_detector`` node: the board's contact changes -> gait events.

``ros2 run lls_control contact_detector``

The board's leg servo debounces each foot switch itself (it switches the
leg between stance and swing on it); the bridge publishes each debounced
change on ``/foot_contact`` (lls_msgs_py/FootContact) at once, stamped with
the board time of its first sample. This node turns each into a touch-down
or lift-off on ``/gait_events`` (lls_msgs_py/GaitEvent) with the hip angle
and the leg angle beta at the event (lls_control.conventions), and warns
when the stance count skips (a change lost on the way).
"""
from __future__ import annotations

from rclpy.node import Node

from lls_control.contact_events import EventKind
from lls_control.nodes.conversions import gait_event_msg, leg_event_of_contact
from lls_control.nodes.node_main import run_node
from lls_control.nodes.parameters import ParamSpec, declare_parameters
from lls_control.nodes.qos import EVENT_QOS
from lls_msgs_py.msg import FootContact, GaitEvent


#: The board debounces the switches (lls_control.leg_servo.ServoConfig.debounce), not this node.
PARAMETERS = (
    ParamSpec('warn_on_lost_events', True, 'log a warning when the stance count skips (contact changes '
              'lost on the way)'),
)


class ContactDetector(Node):
    def __init__(self):
        super().__init__('contact_detector')
        self.p = declare_parameters(self, PARAMETERS)
        self.last_step = None
        self.pub = self.create_publisher(GaitEvent, 'gait_events', EVENT_QOS)
        self.create_subscription(FootContact, 'foot_contact', self.on_contact, EVENT_QOS)

    def on_contact(self, msg: FootContact) -> None:
        ev = leg_event_of_contact(msg)
        if (self.p['warn_on_lost_events'] and self.last_step is not None and ev.kind == EventKind.TOUCHDOWN and ev.step_index != self.last_step + 1):
            self.get_logger().warning(f'touch-down of stance {ev.step_index} after stance {self.last_step}: '
                                      'contact changes were lost on the way')
        self.last_step = ev.step_index
        self.pub.publish(gait_event_msg(ev))


def main(args=None) -> int:
    return run_node(ContactDetector, 'contact_detector', args)


if __name__ == '__main__':
    raise SystemExit(main())
