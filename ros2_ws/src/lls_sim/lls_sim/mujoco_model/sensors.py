"""What the robot can measure (paper V-D) and, separately, the ground truth.

On the robot: a quadrature encoder on each motor shaft (so hip and crank
angles at the gearhead output, quantised to 1 / (4 * CPT * N) of a turn, and
their rates by differencing at the control rate, as a board does), a
contact switch per foot (closed while the claws hold the ground) and,
optionally, a yaw-rate gyro on the body (:class:`YawRateGyro`).  Ground
truth (body pose and velocity, leg forces, foot anchors, applied torques) is
for analysis only; controllers must read :class:`SensorReading`.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Mapping, Optional

import numpy as np

from lls_description.encoders import EncoderParams


class JointEncoders:
    """Quantised joint angles and finite-difference rates for a set of joints."""

    def __init__(self, gear_ratios: np.ndarray, params: EncoderParams):
        self.resolution = 2.0 * math.pi / (params.counts_per_motor_turn * np.asarray(gear_ratios, float))
        self._resolution = self.resolution.tolist()
        self._last_counts = None
        self._last_time = None
        self._velocity = [0.0] * len(self._resolution)

    def reset(self, q: np.ndarray, time: float) -> None:
        self._last_counts = [round(qi / r) for qi, r in zip(np.asarray(q, float).tolist(), self._resolution)]
        self._last_time = time
        self._velocity = [0.0] * len(self._resolution)

    def angles(self, q) -> list:
        """The quantised angles of the true joint angles ``q`` (floats; what the encoders read), rates untouched."""
        return [round(qi / r) * r for qi, r in zip(q, self._resolution)]

    def sample(self, q: np.ndarray, time: float):
        """(angles, rates) at ``time`` from the true joint angles ``q``, as arrays.

        Plain floats for the four joints inside (numpy's per-call cost on 4-element arrays was most of
        the 1 kHz loop's sensing).
        """
        if self._last_counts is None:
            self.reset(q, time)
        res = self._resolution
        counts = [round(qi / r) for qi, r in zip(q.tolist(), res)]
        dt = time - self._last_time
        if dt > 0.0:
            self._velocity = [(c - c0) * r / dt for c, c0, r in zip(counts, self._last_counts, res)]
            self._last_counts = counts
            self._last_time = time
        return np.array([c * r for c, r in zip(counts, res)]), np.array(self._velocity)


@dataclass(frozen=True)
class GyroParams:
    """A MEMS yaw-rate gyro on the body, after the board's at-rest bias calibration.

    ``noise_density`` [rad/s/sqrt(Hz)] white rate noise (2.4e-4 = 0.014 deg/s/sqrt(Hz), a
    BMI088-class part); ``bias`` [rad/s] the residual rate bias (5e-4 rad/s = 0.03 deg/s: 0.6 deg
    of heading drift in 20 s). ``enabled`` false: the robot has encoders and switches only.
    """

    enabled: bool = True
    noise_density: float = 2.4e-4
    bias: float = 5.0e-4

    def validate(self) -> None:
        if not isinstance(self.enabled, bool):
            raise ValueError(f"gyro.enabled = {self.enabled!r} is invalid: must be true or false")
        if not (math.isfinite(self.noise_density) and self.noise_density >= 0.0):
            raise ValueError(f"gyro.noise_density = {self.noise_density!r} is invalid: must be a finite number >= 0")
        if not (math.isfinite(self.bias) and abs(self.bias) <= 0.1):
            raise ValueError(f"gyro.bias = {self.bias!r} is invalid: must be in [-0.1, 0.1] rad/s")


class YawRateGyro:
    """The gyro's reading of a true yaw rate: rate + bias + white noise of std noise_density / sqrt(dt).

    The noise is drawn ``block`` samples at a time (:meth:`next_block`); the plant reads them one per period.
    """

    def __init__(self, params: GyroParams, sample_period: float, seed: int = 0, block: int = 4096):
        self.params = params
        self._sigma = params.noise_density / math.sqrt(sample_period)
        self._block = int(block)
        self.reseed(seed)

    def reseed(self, seed: int) -> None:
        self._rng = np.random.default_rng(seed)

    def next_block(self) -> np.ndarray:
        """The errors [rad/s] of the next ``block`` samples: bias + white noise, one per period (the plant
        adds each to the true rate: lls_plant_gyro_reading)."""
        return np.ascontiguousarray(self.params.bias + self._sigma * self._rng.standard_normal(self._block))


@dataclass(frozen=True)
class SensorReading:
    """One sample of the robot's own sensors at ``time`` [s].

    ``position`` [rad] and ``velocity`` [rad/s] are in the order of
    ``joint_names``; ``contacts`` maps 'left'/'right' to the switch state;
    ``yaw_rate`` [rad/s] the gyro's reading (None on a robot without one).
    """

    time: float
    joint_names: tuple
    position: np.ndarray
    velocity: np.ndarray
    contacts: Mapping[str, bool]
    yaw_rate: Optional[float] = None

    def joint(self, name: str) -> tuple[float, float]:
        i = self.joint_names.index(name)
        return float(self.position[i]), float(self.velocity[i])


@dataclass(frozen=True)
class GroundTruth:
    """Simulator state for analysis (not available to the controllers).

    REP-103 world frame (x forward, y left): ``position`` (x, y) [m], ``yaw``
    [rad], ``velocity`` (vx, vy) [m/s], ``yaw_rate`` [rad/s].  ``leg_force``
    [N] compression positive, along each leg; ``leg_force_world`` (Fx, Fy) the
    ground reaction on the body through each leg; ``stance`` the pinned foot;
    ``joint_torque`` [N m] applied (after the drive limits), ``joint_speed``
    [rad/s] true, ``motor_current`` [A], in ``joint_names`` order.
    """

    time: float
    position: np.ndarray
    yaw: float
    velocity: np.ndarray
    yaw_rate: float
    leg_force: Mapping[str, float]
    leg_force_world: Mapping[str, np.ndarray]
    foot_position: Mapping[str, np.ndarray]
    stance: str | None
    joint_names: tuple
    joint_position: np.ndarray
    joint_speed: np.ndarray
    joint_torque: np.ndarray
    motor_current: np.ndarray

    @property
    def speed(self) -> float:
        return float(np.hypot(*self.velocity))

    @property
    def heading(self) -> float:
        """Direction of the COM velocity from the world +x axis, CCW [rad] (paper delta)."""
        return float(math.atan2(self.velocity[1], self.velocity[0]))


@dataclass(frozen=True)
class TruthSample:
    """The part of the ground truth the bridge publishes, as plain floats (cheap to make and to send).

    time [s]; x, y [m], yaw [rad], vx, vy [m/s], yaw_rate [rad/s] of the body in the world
    frame; leg_force_world[side] = (fx, fy) [N], the force of that leg on the body (zero in
    swing); leg_force[side] [N], axial, positive in compression; stance: 'left', 'right' or None.
    """

    time: float
    x: float
    y: float
    yaw: float
    vx: float
    vy: float
    yaw_rate: float
    leg_force_world: Mapping[str, tuple]
    leg_force: Mapping[str, float]
    stance: Optional[str]
