"""The robot's frames from its joint states and its odometry: what the robot_state node puts on /tf.

Pure Python, no rclpy (the node, :mod:`lls_sim.nodes.robot_state`, only wires messages to it).

* :class:`RobotFrames` is a robot_state_publisher for the tree the MJCF and the URDF are written
  from (:func:`lls_sim.mujoco_model.mjcf_builder.robot_tree`): each joint's transform, parent link
  to child link, is the child's place in its parent turned about (hinge) or moved along (slide)
  the joint's axis by the joint's value. The encoders give four values (``left_hip``,
  ``left_crank``, ``right_hip``, ``right_crank``, as on /joint_states); the crank-slider loop,
  which a URDF cannot close, gives two more per leg from the crank angle alpha
  (:class:`lls_sim.mujoco_model.crank_slider.CrankSlider`, as RobotSim sets them): the rod
  pivot, ``rod_angle(alpha) - alpha``, and the slider, ``s(alpha) - (r + L)``. The piston is not
  measured: its frame is drawn at rest (0).
* :func:`predicted_pose` carries an odometry pose forward on its twist (the stance's mean
  velocity in the body frame and its yaw rate, as /odom gives them once a stance), so that
  odom -> base_link can go out with every joint state between two /odom messages.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Dict, List, Mapping, Optional, Sequence, Tuple

from lls_sim.mujoco_model.crank_slider import CrankSlider
from lls_sim.mujoco_model.mjcf_builder import SIDES, Body

#: The joints the encoders measure (/joint_states), per leg.
MEASURED = ('hip', 'crank')
IDENTITY = (0.0, 0.0, 0.0, 1.0)


@dataclass(frozen=True)
class Transform:
    """``child`` in ``parent``: translation [m] and rotation (quaternion x, y, z, w)."""

    parent: str
    child: str
    translation: Tuple[float, float, float]
    rotation: Tuple[float, float, float, float]


def axis_angle(axis: Sequence[float], angle: float) -> Tuple[float, float, float, float]:
    """The quaternion (x, y, z, w) of a turn by ``angle`` [rad] about the unit vector ``axis``."""
    s = math.sin(angle / 2.0)
    return (axis[0] * s, axis[1] * s, axis[2] * s, math.cos(angle / 2.0))


def yaw_of(x: float, y: float, z: float, w: float) -> float:
    """The yaw [rad] of a quaternion (about z, REP-103)."""
    return math.atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))


class RobotFrames:
    """The transforms of the robot's joints from the measured joint angles.

    ``tree``: the robot (its root is ``base_frame``); ``crank_length``, ``rod_length``: its
    crank-slider (the design's ``leg``), for the loop's closure.
    """

    def __init__(self, tree: Body, crank_length: float, rod_length: float, base_frame: str = 'base_link'):
        self.kinematics = CrankSlider(crank_length, rod_length)
        self.base_frame = base_frame
        self.links = {tree.name: base_frame}
        self.joints: Dict[str, Tuple[str, Body]] = {}     # joint name -> (parent link, child body)
        for parent, body in tree.walk():
            if parent is None:
                continue
            if len(body.joints) != 1:
                raise ValueError(f'body {body.name!r} has {len(body.joints)} joints; RobotFrames needs one')
            self.links[body.name] = body.name
            self.joints[body.joints[0].name] = (self.links[parent.name], body)
        self.measured = tuple(f'{side}_{j}' for side in SIDES for j in MEASURED)
        missing = [name for side in SIDES for name in self.leg_joints(side) if name not in self.joints]
        if missing:
            raise ValueError(f'the tree has no joint(s) {missing}')

    @staticmethod
    def leg_joints(side: str) -> Tuple[str, ...]:
        return tuple(f'{side}_{j}' for j in ('hip', 'crank', 'rod_pivot', 'slider', 'piston'))

    def joint_values(self, measured: Mapping[str, float]) -> Dict[str, float]:
        """Every joint's value of the legs whose hip and crank are in ``measured`` (finite): the
        measured ones, the loop's rod pivot and slider from the crank, the piston at rest."""
        values = {}
        r, L = self.kinematics.crank_length, self.kinematics.rod_length
        for side in SIDES:
            hip, crank = measured.get(f'{side}_hip'), measured.get(f'{side}_crank')
            if hip is None or crank is None or not (math.isfinite(hip) and math.isfinite(crank)):
                continue
            values[f'{side}_hip'] = float(hip)
            values[f'{side}_crank'] = float(crank)
            values[f'{side}_rod_pivot'] = float(self.kinematics.rod_angle(crank)) - float(crank)
            values[f'{side}_slider'] = float(self.kinematics.slider_position(crank)) - (r + L)
            values[f'{side}_piston'] = 0.0
        return values

    def joint_transform(self, name: str, value: float) -> Transform:
        """Parent link -> child link of joint ``name`` at ``value`` [rad or m]."""
        parent, body = self.joints[name]
        joint = body.joints[0]
        x, y, z = body.pos
        if joint.type == 'hinge':
            return Transform(parent, body.name, (x, y, z), axis_angle(joint.axis, value))
        ax, ay, az = joint.axis
        return Transform(parent, body.name, (x + value * ax, y + value * ay, z + value * az), IDENTITY)

    def transforms(self, names: Sequence[str], positions: Sequence[float]) -> List[Transform]:
        """The transforms of a joint state (``names``, ``positions`` as sensor_msgs/JointState), parents
        first; a leg whose hip or crank is missing or not finite is left out."""
        if len(names) != len(positions):
            raise ValueError(f'a joint state has {len(names)} names and {len(positions)} positions')
        values = self.joint_values(dict(zip(names, positions)))
        return [self.joint_transform(name, values[name]) for name in self.joints if name in values]


@dataclass(frozen=True)
class PlanarOdometry:
    """One odometry estimate: the pose (x, y [m], yaw [rad]) at ``stamp`` [s], and the twist it was
    made with: (vx, vy) [m/s] in the body frame, yaw rate [rad/s]."""

    stamp: float
    x: float
    y: float
    yaw: float
    vx: float = 0.0
    vy: float = 0.0
    yaw_rate: float = 0.0


def predicted_pose(odom: PlanarOdometry, t: float, horizon: float) -> Tuple[float, float, float]:
    """(x, y, yaw) at time ``t`` [s]: ``odom``'s pose moved on its twist (constant in the body frame)
    for ``t - stamp`` seconds, clamped to [0, ``horizon``] (0: the pose itself)."""
    dt = min(max(t - odom.stamp, 0.0), max(horizon, 0.0))
    w = odom.yaw_rate
    if abs(w * dt) < 1e-9:                      # straight: the body's velocity turned into the odom frame
        bx, by = odom.vx * dt, odom.vy * dt
    else:                                       # integral of R(w s) (vx, vy) ds over [0, dt]
        sin, one_minus_cos = math.sin(w * dt) / w, (1.0 - math.cos(w * dt)) / w
        bx = sin * odom.vx - one_minus_cos * odom.vy
        by = one_minus_cos * odom.vx + sin * odom.vy
    c, s = math.cos(odom.yaw), math.sin(odom.yaw)
    return odom.x + c * bx - s * by, odom.y + s * bx + c * by, odom.yaw + w * dt


def odometry_transform(odom: Optional[PlanarOdometry], t: float, horizon: float, parent: str,
                       child: str) -> Transform:
    """``parent`` -> ``child`` (odom -> base_link) at ``t``: the predicted pose, or the origin before
    any odometry (the odom frame is the body's at its first stance)."""
    if odom is None:
        return Transform(parent, child, (0.0, 0.0, 0.0), IDENTITY)
    x, y, yaw = predicted_pose(odom, t, horizon)
    return Transform(parent, child, (x, y, 0.0), axis_angle((0.0, 0.0, 1.0), yaw))


class Decimator:
    """Passes at most ``rate`` samples per second of their own time (the first always)."""

    def __init__(self, rate: float):
        if not rate > 0.0:
            raise ValueError(f'rate must be > 0 Hz, got {rate!r}')
        self.period = 1.0 / rate
        self.next: Optional[float] = None

    def take(self, t: float) -> bool:
        """Whether the sample at ``t`` [s] goes out: one a period after the last one that went."""
        if self.next is not None and t < self.next - 1e-6:
            if t >= self.next - 2.0 * self.period:
                return False
            # time went back (a new run, a reset clock): start again
        self.next = t + self.period
        return True
