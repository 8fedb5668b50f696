"""Conversions between ROS messages and the pure core's types (no logic here).

- times: builtin_interfaces/Time <-> seconds / integer nanoseconds;
- legs: the messages' uint8 LEFT/RIGHT <-> the core's 'left'/'right';
- joint states -> {joint name: (q, qd)}; JointImpedance list -> ImpedanceCommand.
"""
from __future__ import annotations

from array import array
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
    commands = list(commands)
    msg = ImpedanceCommand()
    msg.header.stamp = stamp
    msg.name = [c.name for c in commands]
    # Whole float64[] fields as array('d'): one assignment each (1 kHz path).
    msg.position = array('d', [c.position for c in commands])
    msg.velocity = array('d', [c.velocity for c in commands])
    msg.effort = array('d', [c.effort for c in commands])
    msg.kp = array('d', [c.kp for c in commands])
    msg.kd = array('d', [c.kd for c in commands])
    return msg
