"""What the bridge needs from a backend: the MuJoCo robot or the real board.

A backend owns the motors and the 1 kHz leg servo (lls_control.leg_servo):
on the board, the servo runs in the firmware; in the sim, the backend runs
the same servo class next to the physics. The host never takes part in a
control period. It only:

* hands plans to the servo (:meth:`Backend.load_plan`: a StancePlan or a
  SwingPlan, per stance, at stride rate);
* takes what came since it last asked (:meth:`Backend.poll`): decimated
  sensor samples for observers, the servo's contact events at once, and the
  plans the servo refused, each with the backend's time;
* arms and disarms the motors (a new backend starts disarmed), and keeps
  the board's host watchdog fed while the host is healthy
  (:meth:`Backend.keepalive`).

A simulated backend the host steps (:class:`SteppedBackend`) also advances
time (:meth:`SteppedBackend.begin_period` senses the switches and returns the
events, :meth:`SteppedBackend.end_period` commands the joints and steps the
physics), so a lockstep host can answer an event's plans within that event's
own period; :meth:`SteppedBackend.run_periods` steps whole periods up to the
next one with events (the MuJoCo backend: in C). The board's backend has none
of these: nothing on the hardware path raises NotImplementedError.
"""
from __future__ import annotations

import abc
from dataclasses import dataclass, field
from typing import Dict, Mapping, Optional, Tuple

import numpy as np

from lls_control.contact_events import LegEvent
from lls_control.leg_plans import Plan, PlanReject

JOINT_NAMES = ('left_hip', 'left_crank', 'right_hip', 'right_crank')
FEET = ('left', 'right')


class BackendError(RuntimeError):
    """The backend cannot start or has failed (one-line message for the user)."""


@dataclass(frozen=True)
class SensorSample:
    """One sample of the robot's own sensors, as the servo saw it.

    time [s] (backend clock); position [rad], velocity [rad/s] per joint in
    JOINT_NAMES order (encoders); effort [N m]: applied joint torque (None if
    unknown); contacts: the debounced foot switches; step_index: the stance
    under way (n of eqs. 2-4); yaw_rate [rad/s]: the gyro's sample (None
    without a gyro).
    """

    time: float
    position: np.ndarray
    velocity: np.ndarray
    effort: Optional[np.ndarray]
    contacts: Mapping[str, bool]
    step_index: int = 0
    yaw_rate: Optional[float] = None


@dataclass(frozen=True)
class PlanRefusal:
    """A plan the servo would not execute, and why (the leg keeps its last plan)."""

    plan: Plan
    reason: PlanReject


@dataclass(frozen=True)
class BackendUpdate:
    """What :meth:`Backend.poll` returns: everything new since the previous poll, oldest first."""

    samples: Tuple[SensorSample, ...] = ()
    events: Tuple[LegEvent, ...] = ()
    refusals: Tuple[PlanRefusal, ...] = field(default=())
    #: Simulation: ground truth (lls_sim.mujoco_model.sensors.TruthSample) at each sample's time, None
    #: for the samples between (the backend's truth_decimation).
    truths: Tuple = ()


class Backend(abc.ABC):
    """What every backend does, the board's and the simulations': plans in, samples and events out.

    It runs its 1 ms periods itself, in real time (the board, the simulated board process); a
    backend the host steps period by period (lockstep) is a :class:`SteppedBackend`.
    """

    #: True when the backend's clock is simulated (publish /clock, ground truth).
    simulated: bool = False

    @property
    @abc.abstractmethod
    def time(self) -> float:
        """Backend time [s]: sim time, or the board's clock."""

    @property
    def joint_names(self) -> tuple:
        return JOINT_NAMES

    @abc.abstractmethod
    def load_plan(self, plan: Plan) -> None:
        """Hand a stance or swing plan to the servo (refusals come back through poll())."""

    @abc.abstractmethod
    def poll(self) -> BackendUpdate:
        """Samples, events and refusals since the previous call."""

    @abc.abstractmethod
    def latest(self) -> Optional[SensorSample]:
        """The newest sample (None before the first)."""

    @abc.abstractmethod
    def arm(self) -> None:
        """Allow the motors to be driven (BackendError with the reason if the board refuses)."""

    @abc.abstractmethod
    def disarm(self) -> None:
        """Zero torque on every motor and drive nothing until armed again."""

    @property
    @abc.abstractmethod
    def armed(self) -> bool:
        """Whether the motors are driven."""

    def keepalive(self) -> None:
        """The host is healthy: feed the board's host watchdog (serial; nothing in the sim)."""

    @property
    def link_up(self) -> bool:
        """Hardware: whether the board is heard. Simulation: always."""
        return True

    @property
    def fault(self) -> str:
        """Non-empty when the board disarmed itself (watchdog, reset) or refused to arm."""
        return ''

    def ground_truth(self):
        """Simulation ground truth, or None where there is none (hardware)."""
        return None

    def health(self) -> Dict[str, str]:
        """Key/value pairs for /diagnostics (servo counters, link, faults)."""
        return {}

    def close(self) -> None:
        """Release the backend (motors off first)."""


class SteppedBackend(Backend):
    """A simulated backend the host steps period by period (the bridge's lockstep; the standalone loop).

    The host senses a period (:meth:`begin_period`), may load the plans its events ask for, then
    commands and steps it (:meth:`end_period`). The board has no such calls: its periods run on it.
    """

    simulated = True

    @abc.abstractmethod
    def begin_period(self) -> Tuple[LegEvent, ...]:
        """Sense one period's switches; the events it completes (plans may follow)."""

    @abc.abstractmethod
    def end_period(self) -> None:
        """Command the joints from the servo and step the physics one period."""

    def want_samples(self, schedule) -> None:
        """Only the samples ``schedule`` (a :class:`~lls_sim.bridge.sample_schedule.SampleSchedule`)
        names will be used; a backend may skip the others. This default takes them all."""

    def run_periods(self, count: int) -> Tuple[int, Tuple[LegEvent, ...]]:
        """Up to ``count`` whole periods, each as begin_period + end_period would step it;
        (periods finished, events). Stops early at a period whose sensing gives events: that period is
        then begun (its events returned), for the caller to finish with end_period. Call it with no
        period begun. This default steps period by period; a backend may run them faster."""
        for finished in range(count):
            events = self.begin_period()
            if events:
                return finished, events
            self.end_period()
        return count, ()
