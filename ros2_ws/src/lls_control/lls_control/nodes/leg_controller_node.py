"""What the crank and swing controller nodes share: ticks, phases and stance plans.

Each tick the bridge publishes ``/joint_states`` and ``/foot_contact`` with
one stamp; a controller pairs them (:class:`~lls_control.tick_sync.TickSynchronizer`),
runs its own :class:`~lls_control.contact_events.ContactEventDetector` on
them (the same class and inputs as the contact_detector node, so both agree
on every event without an extra hop on the 1 kHz path), and answers with one
``/<node>/joint_commands`` message stamped like the sample it answers.

Stance plans come from the leg-angle planner on ``/touchdown_targets``. The
touch-down that starts stance n is the lift-off of the other leg, whose plan
for stance n+1 the planner derives from that very event; the controller
holds its answer to that tick until the plan is there (at most
``plan_timeout``, then it keeps the previous plan and says so). This makes a
lockstep run deterministic: every plan takes effect at the tick of the event
it was made from, whatever the message timing. In real time that hold would
leave the bridge without commands for the planner's round trip at every
touch-down (the crank of the new stance leg held at its reset angle), so
there ``hold_for_plan`` is false (run_stack.sh sets it): the tick is answered
at once with the previous plan and the new one is applied when it arrives
(only the lifted leg's swing target changes, and the swing profile restarts
smoothly from its current reference). At start, the planner's two initial
plans (step 0) are awaited before the first answer in both cases.

Subclasses build their per-leg core controllers and say what an event and a
plan mean to them.
"""
from __future__ import annotations

import time
from typing import Dict, Optional, Tuple

from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from sensor_msgs.msg import JointState

from lls_control.contact_events import ContactEventDetector, DebounceParams, EventKind
from lls_control.conventions import other_side
from lls_control.nodes.conversions import SIDE_OF_LEG, impedance_msg, joint_map, ns_of, stamp_of_ns
from lls_control.nodes.qos import PLAN_QOS, TICK_QOS
from lls_control.nodes.parameters import ParamSpec, declare_parameters
from lls_control.tick_sync import TickSynchronizer
from lls_msgs_py.msg import FootContact, ImpedanceCommand, TouchdownTarget

SIDES = ('left', 'right')

COMMON_PARAMETERS = (
    ParamSpec('debounce_samples', DebounceParams.samples, 'consecutive samples a new contact state must persist', 1, 100),
    ParamSpec('plan_timeout', 1.0, 'longest wait for the planner\'s stance plan [s]', 0.001, 60.0),
    ParamSpec('hold_for_plan', True, 'hold the answer to an event\'s tick until the plan made from that event '
              'is there (deterministic lockstep); false: answer at once and apply the plan when it arrives '
              '(real time)'),
)


class LegControllerNode(Node):
    """Base class: per-tick pairing, phase detection and plan hand-over."""

    def __init__(self, name: str, parameters):
        super().__init__(name)
        self.p = declare_parameters(self, COMMON_PARAMETERS + tuple(parameters))
        self.sync = TickSynchronizer()
        self.detector: Optional[ContactEventDetector] = None
        self.legs: Optional[Dict[str, object]] = None
        self.plans: Dict[Tuple[str, int], TouchdownTarget] = {}
        self.needed: list = []               # plans (side, step) the pending tick waits for
        self.pending: Optional[int] = None   # stamp [ns] of the tick not yet answered
        self.needed_since = 0.0              # wall time the oldest needed plan was first needed
        self.tick_data = None                # (t, joints, contacts) of the latest tick
        self.last_answer: Optional[ImpedanceCommand] = None
        qos = TICK_QOS
        self.pub = self.create_publisher(ImpedanceCommand, f'/{name}/joint_commands', qos)
        self.create_subscription(JointState, '/joint_states',
                                 lambda m: self.on_sample('joint_states', m), qos)
        self.create_subscription(FootContact, '/foot_contact',
                                 lambda m: self.on_sample('foot_contact', m), qos)
        self.create_subscription(TouchdownTarget, '/touchdown_targets', self.on_plan, PLAN_QOS)
        self.create_timer(0.02, self.check_plan_timeout, clock=Clock(clock_type=ClockType.STEADY_TIME))

    # ----------------------------------------------------------- subclass hooks
    def make_legs(self, t: float, joints, contacts, plans: Dict[str, TouchdownTarget]) -> Dict[str, object]:
        raise NotImplementedError

    def leg_event(self, event, joints) -> None:
        raise NotImplementedError

    def apply_plan(self, plan: TouchdownTarget, t: float) -> None:
        raise NotImplementedError

    # ----------------------------------------------------------- ticks
    def on_sample(self, kind: str, msg) -> None:
        stamp_ns = ns_of(msg.header.stamp)
        done = self.sync.add(kind, stamp_ns, msg)
        if done is None:
            # The bridge re-sends a tick whose answer it did not get: answer again.
            if (kind == 'joint_states' and self.pending is None and self.last_answer is not None
                    and stamp_ns == self.sync.last_complete_ns):
                self.pub.publish(self.last_answer)
            return
        stamp_ns, pair = done
        fc = pair['foot_contact']
        t = stamp_ns * 1e-9
        joints = joint_map(pair['joint_states'])
        contacts = {'left': bool(fc.left), 'right': bool(fc.right)}
        self.tick_data = (t, joints, contacts)
        if self.detector is None:
            self.detector = ContactEventDetector(contacts, DebounceParams(self.p['debounce_samples']))
            self.needed = [('left', 0), ('right', 0)]
        else:
            for ev in self.detector.update(t, contacts, {s: joints[f'{s}_hip'][0] for s in SIDES}):
                self.leg_event(ev, joints)
                if ev.kind == EventKind.TOUCHDOWN:
                    if not self.needed:
                        self.needed_since = time.monotonic()
                    self.needed.append((other_side(ev.side), ev.step_index + 1))
        self.pending = stamp_ns
        self.try_answer()

    def on_plan(self, msg: TouchdownTarget) -> None:
        self.plans[(SIDE_OF_LEG[msg.leg], int(msg.step_index))] = msg
        if self.pending is not None:
            self.try_answer()
        elif self.legs is not None and self.needed and not self.missing_plans():
            self.use_needed_plans()      # not held (real time): from the next tick on

    def missing_plans(self) -> list:
        return [key for key in self.needed if key not in self.plans]

    def try_answer(self) -> None:
        """Apply the plans the pending tick needs, then answer it; or keep waiting (hold_for_plan)."""
        if self.missing_plans():
            if self.legs is not None and not self.p['hold_for_plan']:
                self.answer()            # with the previous plans; the new one is applied on arrival
            return
        self.use_needed_plans()
        self.answer()

    def use_needed_plans(self) -> None:
        t, joints, contacts = self.tick_data
        if self.legs is None:
            initial = {side: self.plans[(side, 0)] for side in SIDES}
            self.legs = self.make_legs(t, joints, contacts, initial)
        else:
            for key in self.needed:
                if key in self.plans:
                    self.apply_plan(self.plans[key], t)
        self.needed = []
        for key in [k for k in self.plans if k[1] + 4 < self.detector.step_index]:
            del self.plans[key]   # old plans: keep the dict small

    def answer(self) -> None:
        t = self.tick_data[0]
        msg = impedance_msg([leg.command(t) for leg in self.legs.values()], stamp_of_ns(self.pending))
        self.pub.publish(msg)
        self.last_answer = msg
        self.pending = None

    def check_plan_timeout(self) -> None:
        if not self.needed or (self.pending is None and self.p['hold_for_plan']):
            return
        if time.monotonic() - self.needed_since < self.p['plan_timeout']:
            return
        missing = [f'{side} stance {step}' for side, step in self.needed if (side, step) not in self.plans]
        if self.legs is None:
            self.get_logger().warning(
                f'no initial plans from leg_angle_planner on /touchdown_targets yet ({", ".join(missing)})',
                throttle_duration_sec=5.0)
            return
        self.get_logger().warning(
            f'no plan for {", ".join(missing)} from leg_angle_planner after '
            f'{self.p["plan_timeout"]:g} s: keeping the previous plan')
        self.needed = [k for k in self.needed if k in self.plans]
        self.use_needed_plans()
        if self.pending is not None:
            self.answer()
