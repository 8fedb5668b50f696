"""Conversions between ROS messages and the pure core's types (no logic here).

- times: builtin_interfaces/Time <-> seconds / integer nanoseconds;
- legs: the messages' uint8 LEFT/RIGHT <-> the core's 'left'/'right';
- LegEvent <-> GaitEvent / FootContact; PlannedTouchdown <-> TouchdownTarget;
  StancePlan, SwingPlan <-> their messages (one pair of functions: the fields match by name).
"""
from __future__ import annotations

import dataclasses
import math
import re

from builtin_interfaces.msg import Time

from lls_control.contact_events import EventKind, LegEvent
from lls_control.conventions import hip_angle_to_leg_angle
from lls_control.gait_planner import PlannedTouchdown
from lls_control.leg_plans import Plan, StancePlan, SwingPlan
from lls_msgs_py.msg import FootContact, GaitEvent, TouchdownTarget
from lls_msgs_py.msg import StancePlan as StancePlanMsg
from lls_msgs_py.msg import SwingPlan as SwingPlanMsg

SIDE_OF_LEG = {GaitEvent.LEFT: 'left', GaitEvent.RIGHT: 'right'}
LEG_OF_SIDE = {'left': GaitEvent.LEFT, 'right': GaitEvent.RIGHT}


#: The bridge's ``~/arm`` reply (std_srvs/Trigger message) once armed: the robot time it armed at and
#: its stepping (lockstep or realtime).
ARMED_REPLY = 'armed at t={:.6f} s, stepping {}'
_ARMED_AT = re.compile(r'^armed at t=([-+0-9.eE]+) s(?:, stepping (lockstep|realtime))?$')


def armed_reply(t: float, stepping: str) -> str:
    """The ``~/arm`` reply message of a bridge armed at robot time ``t`` [s], stepping ``stepping``."""
    return ARMED_REPLY.format(t, stepping)


def armed_time(message: str):
    """The robot time [s] an ``~/arm`` reply says the bridge armed at; None if it does not say."""
    match = _ARMED_AT.match(message)
    return float(match.group(1)) if match else None


def armed_stepping(message: str):
    """The stepping ('lockstep', 'realtime') an ``~/arm`` reply says the bridge runs; None if it does not
    say."""
    match = _ARMED_AT.match(message)
    return match.group(2) if match else None


def stamp_of(t: float) -> Time:
    """builtin_interfaces/Time of a time in seconds (rounded to the nanosecond)."""
    ns = int(round(t * 1e9))
    return Time(sec=ns // 1_000_000_000, nanosec=ns % 1_000_000_000)


def ns_of(stamp: Time) -> int:
    """Integer nanoseconds of a builtin_interfaces/Time."""
    return int(stamp.sec) * 1_000_000_000 + int(stamp.nanosec)


# ---------------------------------------------------------------- events and plans
def yaw_quaternion(yaw: float) -> tuple:
    """(x, y, z, w) of a rotation by ``yaw`` [rad] about +z."""
    return 0.0, 0.0, math.sin(0.5 * yaw), math.cos(0.5 * yaw)


def yaw_of(q) -> float:
    """The rotation about +z [rad] of a geometry_msgs/Quaternion (REP-103 yaw)."""
    return math.atan2(2.0 * (q.w * q.z + q.x * q.y), 1.0 - 2.0 * (q.y * q.y + q.z * q.z))


def nan_for_none(value) -> float:
    """A message's float64 of an optional reading: NaN stands for 'not measured'."""
    return math.nan if value is None else float(value)


def none_for_nan(value: float):
    """The optional reading of a message's float64 (NaN: None)."""
    value = float(value)
    return None if math.isnan(value) else value


def leg_event_of(msg: GaitEvent) -> LegEvent:
    """The core's LegEvent of a GaitEvent message."""
    kind = EventKind.TOUCHDOWN if msg.event == GaitEvent.TOUCHDOWN else EventKind.LIFTOFF
    return LegEvent(kind, SIDE_OF_LEG[msg.leg], ns_of(msg.header.stamp) * 1e-9, float(msg.hip_angle),
                    int(msg.step_index), none_for_nan(msg.crank_angle), none_for_nan(msg.yaw))


def gait_event_msg(ev: LegEvent) -> GaitEvent:
    """The GaitEvent message of a LegEvent, with beta^TD or beta^LO (lls_control.conventions)."""
    td = ev.kind == EventKind.TOUCHDOWN
    msg = GaitEvent(leg=LEG_OF_SIDE[ev.side], event=GaitEvent.TOUCHDOWN if td else GaitEvent.LIFTOFF,
                    hip_angle=float(ev.hip_angle),
                    beta=hip_angle_to_leg_angle(ev.hip_angle, ev.side, 'td' if td else 'lo'),
                    step_index=int(ev.step_index), crank_angle=nan_for_none(ev.crank_angle),
                    yaw=nan_for_none(ev.yaw))
    msg.header.stamp = stamp_of(ev.time)
    msg.header.frame_id = 'base_link'
    return msg


def foot_contact_msg(ev: LegEvent, contacts) -> FootContact:
    """The /foot_contact message of one debounced change (``contacts``: both feet after it)."""
    msg = FootContact(leg=LEG_OF_SIDE[ev.side], left=bool(contacts['left']), right=bool(contacts['right']),
                      hip_angle=float(ev.hip_angle), step_index=int(ev.step_index),
                      crank_angle=nan_for_none(ev.crank_angle), yaw=nan_for_none(ev.yaw))
    msg.header.stamp = stamp_of(ev.time)
    msg.header.frame_id = 'base_link'
    return msg


def leg_event_of_contact(msg: FootContact) -> LegEvent:
    """The LegEvent a /foot_contact change stands for (the leg's new state says which kind)."""
    side = SIDE_OF_LEG[msg.leg]
    down = msg.left if side == 'left' else msg.right
    return LegEvent(EventKind.TOUCHDOWN if down else EventKind.LIFTOFF, side,
                    ns_of(msg.header.stamp) * 1e-9, float(msg.hip_angle), int(msg.step_index),
                    none_for_nan(msg.crank_angle), none_for_nan(msg.yaw))


def planned_touchdown_of(msg: TouchdownTarget) -> PlannedTouchdown:
    """The core's PlannedTouchdown of a TouchdownTarget message."""
    return PlannedTouchdown(SIDE_OF_LEG[msg.leg], int(msg.step_index), msg.beta_target, msg.hip_target,
                            msg.beta_des_td, msg.beta_des_lo, msg.omega, msg.crank_phase_td,
                            msg.stance_duration, msg.c1, msg.c2, msg.c3, msg.yaw_kp, msg.yaw_kd, msg.yaw_td,
                            msg.yaw_rate_td, msg.course)


def touchdown_target_msg(t: PlannedTouchdown, stamp: Time) -> TouchdownTarget:
    msg = TouchdownTarget(leg=LEG_OF_SIDE[t.side], beta_target=t.beta, hip_target=t.hip_angle,
                          beta_des_td=t.beta_des_td, beta_des_lo=t.beta_des_lo, c1=t.c1, c2=t.c2, c3=t.c3,
                          omega=t.omega, crank_phase_td=t.crank_phase_td, stance_duration=t.stance_duration,
                          step_index=t.step_index, yaw_kp=t.yaw_kp, yaw_kd=t.yaw_kd, yaw_td=t.yaw_td,
                          yaw_rate_td=t.yaw_rate_td, course=t.course)
    msg.header.stamp = stamp
    msg.header.frame_id = 'base_link'
    return msg


PLAN_MSG_TYPES = {StancePlan: StancePlanMsg, SwingPlan: SwingPlanMsg}
PLAN_OF_MSG_TYPE = {msg_type: plan_type for plan_type, msg_type in PLAN_MSG_TYPES.items()}


def plan_to_msg(plan: Plan, stamp: Time):
    """The StancePlan or SwingPlan message of a plan: its fields by name, the side as ``leg``."""
    fields = {f.name: getattr(plan, f.name) for f in dataclasses.fields(plan) if f.name != 'side'}
    msg = PLAN_MSG_TYPES[type(plan)](leg=LEG_OF_SIDE[plan.side], **fields)
    msg.header.stamp = stamp
    msg.header.frame_id = 'base_link'
    return msg


def msg_to_plan(msg) -> Plan:
    """The StancePlan or SwingPlan of its message (the inverse of :func:`plan_to_msg`)."""
    plan_type = PLAN_OF_MSG_TYPE[type(msg)]
    fields = {f.name: getattr(msg, f.name) for f in dataclasses.fields(plan_type) if f.name != 'side'}
    return plan_type(side=SIDE_OF_LEG[msg.leg], **fields)
