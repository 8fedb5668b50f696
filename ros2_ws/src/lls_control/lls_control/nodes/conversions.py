"""Conversions between ROS messages and the pure core's types (no logic here).

- times: builtin_interfaces/Time <-> seconds / integer nanoseconds;
- legs: the messages' uint8 LEFT/RIGHT <-> the core's 'left'/'right';
- joint states -> {joint name: (q, qd)}; JointImpedance list -> ImpedanceCommand.
"""
from __future__ import annotations

from typing import Dict, Iterable, Tuple

from builtin_interfaces.msg import Time

from lls_control.impedance import JointImpedance
from lls_msgs_py.msg import GaitEvent, ImpedanceCommand

SIDE_OF_LEG = {GaitEvent.LEFT: 'left', GaitEvent.RIGHT: 'right'}
LEG_OF_SIDE = {'left': GaitEvent.LEFT, 'right': GaitEvent.RIGHT}


def stamp_of(t: float) -> Time:
    """builtin_interfaces/Time of a time in seconds (rounded to the nanosecond)."""
    ns = int(round(t * 1e9))
    return Time(sec=ns // 1_000_000_000, nanosec=ns % 1_000_000_000)


def stamp_of_ns(ns: int) -> Time:
    return Time(sec=ns // 1_000_000_000, nanosec=ns % 1_000_000_000)


def ns_of(stamp: Time) -> int:
    """Integer nanoseconds of a builtin_interfaces/Time."""
    return int(stamp.sec) * 1_000_000_000 + int(stamp.nanosec)


def joint_map(js) -> Dict[str, Tuple[float, float]]:
    """{name: (position, velocity)} of a sensor_msgs/JointState."""
    vel = list(js.velocity) if len(js.velocity) == len(js.name) else [0.0] * len(js.name)
    return {n: (float(p), float(v)) for n, p, v in zip(js.name, js.position, vel)}


def impedance_msg(commands: Iterable[JointImpedance], stamp: Time) -> ImpedanceCommand:
    """An ImpedanceCommand answering the sample stamped ``stamp``."""
    msg = ImpedanceCommand()
    msg.header.stamp = stamp
    for c in commands:
        msg.name.append(c.name)
        msg.position.append(c.position)
        msg.velocity.append(c.velocity)
        msg.effort.append(c.effort)
        msg.kp.append(c.kp)
        msg.kd.append(c.kd)
    return msg
