"""Read an MCAP recording of the graph back into the runner's log format.

The standalone runner and its plots (lls_sim.mujoco_model.plots) work on a
log dict of arrays (t, x, y, yaw, vx, vy, yaw_rate, fx, fy) plus the contact
events; :func:`load_recording` builds the same from a recording's
``/ground_truth/odom``, ``/ground_truth/leg_forces`` and ``/gait_events``,
decoded with mcap_ros2, so one plotting implementation serves both.
"""
from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np

from lls_control.contact_events import EventKind, LegEvent

SIDE_OF_LEG = {0: 'left', 1: 'right'}


LOG_FIELDS = ('t', 'x', 'y', 'yaw', 'vx', 'vy', 'yaw_rate')


def _seconds(stamp) -> float:
    return stamp.sec + stamp.nanosec * 1e-9


def odom_row(msg) -> tuple:
    """(t, x, y, yaw, vx, vy, yaw_rate) of a nav_msgs/Odometry (live or decoded from MCAP).

    The twist is in base_link (as nav_msgs specifies); it is rotated back to
    the world frame the runner's log uses.
    """
    q = msg.pose.pose.orientation
    yaw = 2.0 * math.atan2(q.z, q.w)
    c, s = math.cos(yaw), math.sin(yaw)
    bx, by = msg.twist.twist.linear.x, msg.twist.twist.linear.y
    return (_seconds(msg.header.stamp), msg.pose.pose.position.x, msg.pose.pose.position.y,
            yaw, c * bx - s * by, s * bx + c * by, msg.twist.twist.angular.z)


def load_recording(path: str) -> SimpleNamespace:
    """(log, events) of a recording, as ``.log`` (dict of arrays) and ``.events`` (LegEvents)."""
    from mcap_ros2.reader import read_ros2_messages

    odom, forces, events = [], {}, []
    for m in read_ros2_messages(str(path), topics=['/ground_truth/odom', '/ground_truth/leg_forces',
                                                    '/gait_events']):
        msg = m.ros_msg
        if m.channel.topic == '/ground_truth/odom':
            odom.append(odom_row(msg))
        elif m.channel.topic == '/ground_truth/leg_forces':
            forces[_seconds(msg.header.stamp)] = (msg.left_force.x + msg.right_force.x,
                                                  msg.left_force.y + msg.right_force.y)
        else:
            kind = EventKind.TOUCHDOWN if msg.event == 0 else EventKind.LIFTOFF
            events.append(LegEvent(kind, SIDE_OF_LEG[msg.leg], _seconds(msg.header.stamp),
                                   msg.hip_angle, msg.step_index))
    if not odom:
        raise ValueError(f'{path}: no /ground_truth/odom messages (was it a simulation run?)')
    odom.sort()
    arr = np.array(odom)
    log = {k: arr[:, i] for i, k in enumerate(LOG_FIELDS)}
    f = np.array([forces.get(t, (np.nan, np.nan)) for t in log['t']])
    log['fx'], log['fy'] = f[:, 0], f[:, 1]
    events.sort(key=lambda e: (e.time, e.kind != EventKind.LIFTOFF))
    return SimpleNamespace(log=log, events=events)
