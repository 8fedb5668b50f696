"""What the bridge needs from a backend: the MuJoCo robot or the real board.

A backend owns the motors. The bridge sets impedance setpoints on it
(:meth:`Backend.apply`), reads the robot's own sensors (:meth:`Backend.read`:
encoders and foot switches, the same on both backends), and, in simulation,
advances time (:meth:`Backend.advance`) and offers ground truth.
Motors are driven only between :meth:`Backend.arm` and :meth:`Backend.disarm`;
a new backend starts disarmed.
"""
from __future__ import annotations

import abc
from typing import Callable, Iterable, Optional

from lls_control.impedance import JointImpedance

JOINT_NAMES = ('left_hip', 'left_crank', 'right_hip', 'right_crank')
FEET = ('left', 'right')


class BackendError(RuntimeError):
    """The backend cannot start or has failed (one-line message for the user)."""


class Backend(abc.ABC):
    """Common interface of the MuJoCo and serial backends."""

    #: True when the backend's clock is simulated (publish /clock, lockstep possible).
    simulated: bool = False

    @property
    @abc.abstractmethod
    def time(self) -> float:
        """Backend time [s]: sim time, or the board's clock."""

    @property
    def joint_names(self) -> tuple:
        return JOINT_NAMES

    @abc.abstractmethod
    def read(self):
        """The latest sensor sample (lls_sim.mujoco_model.sensors.SensorReading)."""

    @abc.abstractmethod
    def apply(self, commands: Iterable[JointImpedance], stamp: Optional[float] = None) -> None:
        """Set impedance setpoints of the named joints (others keep theirs).

        ``stamp`` [s, backend time]: the sample the commands were computed from
        (None: the latest). The board uses it to execute a setpoint that was in
        flight for a period or two as meant (serial backend), and so does the
        MuJoCo backend in real time (RobotSim.apply_impedance); in lockstep a
        command is always applied at its own sample, age 0.
        """

    @abc.abstractmethod
    def zero_torque(self, joints: Optional[Iterable[str]] = None) -> None:
        """Command zero torque on the named joints (all if None)."""

    @abc.abstractmethod
    def arm(self) -> None:
        """Allow the motors to be driven."""

    @abc.abstractmethod
    def disarm(self) -> None:
        """Zero torque on every motor and refuse setpoints until armed again."""

    @property
    @abc.abstractmethod
    def armed(self) -> bool:
        """Whether the motors may be driven."""

    def advance(self) -> None:
        """Simulated backends: step one control period. Hardware: nothing (time is real)."""

    def drive_periods(self, on_period: Optional[Callable[[], None]]) -> bool:
        """Hardware: call ``on_period()`` from the backend's own reader thread each period.

        A hardware backend (the serial board) calls it as each period's sample
        arrives, and after 1.5 periods without one, and returns True: the
        bridge's real-time tick runs from it. ``None``: stop; no call is
        running once this returns. Default: False (simulated backends, which
        the bridge steps itself).
        """
        return False

    def ground_truth(self):
        """Simulation ground truth, or None where there is none (hardware)."""
        return None

    def applied_torque(self):
        """Joint torques [N m] the motors apply (JointState effort), or None if unknown."""
        return None

    def diagnostics(self) -> dict:
        """Key/value pairs for /diagnostics."""
        return {}

    def close(self) -> None:
        """Release the backend (motors off first)."""
