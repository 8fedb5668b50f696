"""``contact_detector`` node: raw foot contacts -> debounced gait events.

``ros2 run lls_control contact_detector``

Subscribes to ``/foot_contact`` (lls_msgs_py/FootContact) and
``/joint_states`` (sensor_msgs/JointState), pairs them by stamp, runs
:class:`lls_control.contact_events.ContactEventDetector` and publishes each
touch-down / lift-off on ``/gait_events`` (lls_msgs_py/GaitEvent) with the
hip angle and the leg angle beta at the event (lls_control.conventions).
"""
from __future__ import annotations

from rclpy.node import Node
from sensor_msgs.msg import JointState

from lls_control.contact_events import ContactEventDetector, DebounceParams, EventKind
from lls_control.conventions import hip_angle_to_leg_angle
from lls_control.nodes.conversions import LEG_OF_SIDE, joint_map, ns_of, stamp_of
from lls_control.nodes.node_main import run_node
from lls_control.nodes.qos import EVENT_QOS, TICK_QOS
from lls_control.nodes.parameters import ParamSpec, declare_parameters
from lls_control.tick_sync import TickSynchronizer
from lls_msgs_py.msg import FootContact, GaitEvent

PARAMETERS = (
    ParamSpec('debounce_samples', DebounceParams.samples, 'consecutive samples a new contact state must persist', 1, 100),
)


class ContactDetector(Node):
    def __init__(self):
        super().__init__('contact_detector')
        self.p = declare_parameters(self, PARAMETERS)
        self.debounce = DebounceParams(self.p['debounce_samples'])
        self.detector = None
        self.sync = TickSynchronizer()
        qos = TICK_QOS
        self.pub = self.create_publisher(GaitEvent, '/gait_events', EVENT_QOS)
        self.create_subscription(JointState, '/joint_states',
                                 lambda m: self.on_sample('joint_states', m), qos)
        self.create_subscription(FootContact, '/foot_contact',
                                 lambda m: self.on_sample('foot_contact', m), qos)

    def on_sample(self, kind, msg) -> None:
        done = self.sync.add(kind, ns_of(msg.header.stamp), msg)
        if done is None:
            return
        stamp_ns, pair = done
        fc, joints = pair['foot_contact'], joint_map(pair['joint_states'])
        contacts = {'left': fc.left, 'right': fc.right}
        if self.detector is None:
            self.detector = ContactEventDetector(contacts, self.debounce)
            return
        hips = {s: joints[f'{s}_hip'][0] for s in ('left', 'right')}
        for ev in self.detector.update(stamp_ns * 1e-9, contacts, hips):
            self.pub.publish(self.event_msg(ev))

    @staticmethod
    def event_msg(ev) -> GaitEvent:
        td = ev.kind == EventKind.TOUCHDOWN
        msg = GaitEvent(leg=LEG_OF_SIDE[ev.side],
                        event=GaitEvent.TOUCHDOWN if td else GaitEvent.LIFTOFF,
                        hip_angle=ev.hip_angle,
                        beta=hip_angle_to_leg_angle(ev.hip_angle, ev.side, 'td' if td else 'lo'),
                        step_index=ev.step_index)
        msg.header.stamp = stamp_of(ev.time)
        msg.header.frame_id = 'base_link'
        return msg


def main(args=None) -> int:
    return run_node(ContactDetector, 'contact_detector', args)


if __name__ == '__main__':
    raise SystemExit(main())
