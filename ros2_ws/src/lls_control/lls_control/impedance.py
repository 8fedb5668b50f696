"""The joint impedance law: the one implementation used by the sim and the board.

    tau = kp * (q_des - q) + kd * (qd_des - qd) + tau_ff

The controllers (crank, swing) output :class:`JointImpedance` setpoints, one
per joint, at 1 kHz; the executor (the MuJoCo bridge every physics substep,
later the board emulator) evaluates :func:`impedance_torque` on the latest
setpoint.  Field names follow the future impedance message
(name[], position[], velocity[], effort[], kp[], kd[]).

:func:`impedance_torque` is written with plain arithmetic so the same
function works on one :class:`JointImpedance` with scalar ``q, qd`` and on an
:class:`ImpedanceBatch` (numpy arrays, one entry per joint).
"""
from __future__ import annotations

import math
from array import array
from dataclasses import dataclass
from typing import Sequence

import numpy as np


@dataclass(frozen=True)
class JointImpedance:
    """Impedance setpoint of one joint.

    name: joint name (``left_hip``, ``left_crank``, ``right_hip``, ``right_crank``);
    position [rad], velocity [rad/s]: the desired q and qd; effort [N m]: the
    feed-forward torque tau_ff; kp [N m/rad] >= 0, kd [N m s/rad] >= 0.
    """

    name: str
    position: float = 0.0
    velocity: float = 0.0
    effort: float = 0.0
    kp: float = 0.0
    kd: float = 0.0

    def __post_init__(self) -> None:
        # Fast path (1 kHz, four joints): a finite sum means every term is finite.
        if (isinstance(self.name, str) and self.name and self.kp >= 0.0 and self.kd >= 0.0
                and math.isfinite(self.position + self.velocity + self.effort + self.kp + self.kd)):
            return
        if not isinstance(self.name, str) or not self.name:
            raise ValueError(f"JointImpedance.name must be a non-empty string, got {self.name!r}")
        for field_name in ("position", "velocity", "effort", "kp", "kd"):
            value = getattr(self, field_name)
            if not math.isfinite(value):
                raise ValueError(f"JointImpedance({self.name}).{field_name} must be finite, got {value!r}")
        if self.kp < 0.0:
            raise ValueError(f"JointImpedance({self.name}).kp must be >= 0 N m/rad, got {self.kp!r}")
        if self.kd < 0.0:
            raise ValueError(f"JointImpedance({self.name}).kd must be >= 0 N m s/rad, got {self.kd!r}")

    @classmethod
    def free(cls, name: str) -> "JointImpedance":
        """Zero torque (kp = kd = tau_ff = 0): the joint is free."""
        return cls(name=name)


def impedance_affine(cmd, age=0.0):
    """The law as an affine function of the joint state: tau = offset + slope_q q + slope_qd qd.

    Returns ``(offset, slope_q, slope_qd)`` = (kp (q_des + qd_des age) + kd qd_des + tau_ff, -kp, -kd).
    This is the form an executor that evaluates the law itself at its own
    rate takes (MuJoCo's affine-bias actuator in the sim: force = ctrl +
    biasprm[1] q + biasprm[2] qd, see lls_sim.mujoco_model.robot_sim).

    ``age`` [s] (scalar or per joint): how long before the present the sample
    the setpoint was computed from was taken. The desired position moves on
    along the desired velocity, q_des + qd_des age, so a setpoint that spent a
    control period or two on its way from the sample to the motor is executed
    at the reference it meant, not at one that is late by as much. Age 0 (the
    default; lockstep, the standalone loop) is the law as written.
    """
    return affine_terms(cmd.position, cmd.velocity, cmd.effort, cmd.kp, cmd.kd, age)


def affine_terms(position, velocity, effort, kp, kd, age=0.0):
    """:func:`impedance_affine` on the five setpoint values (floats or arrays): the one formula."""
    return kp * (position + velocity * age) + kd * velocity + effort, -kp, -kd


def impedance_torque(cmd, q, qd, age=0.0):
    """tau = kp (q_des + qd_des age - q) + kd (qd_des - qd) + tau_ff  [N m], via :func:`impedance_affine`.

    ``cmd`` is a :class:`JointImpedance` (then q, qd are floats) or an
    :class:`ImpedanceBatch` (then q, qd are arrays in the batch's joint order);
    ``age`` as in :func:`impedance_affine` (0: tau = kp (q_des - q) + kd (qd_des - qd) + tau_ff).
    """
    offset, slope_q, slope_qd = impedance_affine(cmd, age)
    return offset + slope_q * q + slope_qd * qd


class ImpedanceBatch:
    """Setpoints of a fixed list of joints as arrays (what an executor holds between commands).

    ``update`` overwrites the entries of the joints named in the commands and
    leaves the others at their last setpoint, like the board does.

    The five arrays (:data:`FIELDS`) are rows of one block of memory,
    :attr:`buffer` (a flat ``array('d')``): entry ``buffer[k * size + i]`` is
    field k of joint i; the numpy rows (:attr:`values`) are views of it, so a
    1 kHz writer (``lls_board.leg_servo.GaitServo.command_into``) fills both at once.
    """

    FIELDS = ("position", "velocity", "effort", "kp", "kd")

    def __init__(self, joint_names: Sequence[str]):
        self.names = tuple(joint_names)
        self._index = {n: i for i, n in enumerate(self.names)}
        self.size = len(self.names)
        self.buffer = array("d", bytes(8 * len(self.FIELDS) * self.size))
        self.values = np.frombuffer(self.buffer).reshape(len(self.FIELDS), self.size)
        self.position, self.velocity, self.effort, self.kp, self.kd = self.values

    def index(self, name: str) -> int:
        try:
            return self._index[name]
        except KeyError:
            raise ValueError(f"unknown joint {name!r}; known joints {list(self.names)}") from None

    def update(self, commands: Sequence[JointImpedance]) -> None:
        buf, n = self.buffer, self.size
        for c in commands:
            i = self.index(c.name)
            buf[i], buf[n + i], buf[2 * n + i], buf[3 * n + i], buf[4 * n + i] = (
                c.position, c.velocity, c.effort, c.kp, c.kd)

    def get(self, name: str) -> JointImpedance:
        i = self.index(name)
        return JointImpedance(name, float(self.position[i]), float(self.velocity[i]),
                              float(self.effort[i]), float(self.kp[i]), float(self.kd[i]))

    def clear(self) -> None:
        """All joints free."""
        self.values[:] = 0.0
