"""The MuJoCo distributed-mass robot as a bridge backend, with the board's leg servo beside it.

The sim does what the board does, with the same code: each control period
the board firmware's servo (:class:`lls_board.leg_servo.GaitServo`, the C
firmware's ``servo.c``) senses the foot switches and
the encoders (RobotSim.sensors), switches the legs, and its setpoints go to
the impedance law that RobotSim evaluates at every physics substep.

The robot starts on the periodic gait of the gait table at the commanded
speed (a left stance), disarmed: while disarmed every joint gets zero
torque. The servo starts with step-0 plans from that gait and the configured
gains (lls_control.controller_config.ControllerConfig.servo_config); the host's plans replace them.
Plans are queued by :meth:`MujocoBackend.load_plan` (any thread) and loaded
between :meth:`begin_period` (sense) and :meth:`end_period` (command, step):
in lockstep within the period of the event they answer, in real time in the
first period after they arrive, as on the board. :meth:`run_periods` steps
the periods between in C (lls_plant's ``lls_loop_run``), returning to Python
only where a sample is due, a period senses events or the caller's count is
reached: the same periods, samples and events as period-by-period stepping.
"""
from __future__ import annotations

import collections
import math
from dataclasses import dataclass, replace
from typing import Optional, Tuple

import ctypes

from lls_board.leg_servo import GaitServo, leg_events
from lls_control.climb_feedback import ClimbFeedback
from lls_control.controller_config import ControllerConfig
from lls_control.gait_planner import initial_gait
from lls_control.gait_table import GaitPoint, GaitTable
from lls_control.leg_plans import Plan
from lls_plant import plant_library as pl
from lls_sim.bridge.backend import BackendUpdate, PlanRefusal, SensorSample, SteppedBackend
from lls_sim.bridge.sample_schedule import SampleSchedule

from .gaits import gait_table_for
from .robot_params import RobotDesign, TerrainParams
from .robot_sim import InitialState, RobotSim

#: a C loop check period no run reaches (no samples)
NEVER = 2**62


@dataclass(frozen=True)
class BackendSnapshot:
    """A MujocoBackend's state between two periods (:meth:`MujocoBackend.snapshot`)."""

    sim: object              # robot_sim.SimSnapshot
    servo: bytes             # the firmware's lls_servo
    loop: bytes              # the C loop (lls_loop)
    inbox: tuple             # plans queued for the next period
    armed: bool


class MujocoBackend(SteppedBackend):
    """RobotSim + GaitServo behind the SteppedBackend interface."""

    def __init__(self, speed: float, seed: Optional[int] = 0, gait_table: Optional[GaitTable] = None,
                 sim: Optional[RobotSim] = None, controllers: ControllerConfig = ControllerConfig(),
                 sample_decimation: Optional[int] = 5, truth_decimation: int = 1,
                 terrain: TerrainParams = TerrainParams(), climb: Optional[ClimbFeedback] = None,
                 gait: Optional[GaitPoint] = None, stance: str = 'left', initial_plans: Optional[dict] = None):
        """``terrain``: the running plane of a robot built here (``sim`` None); the gaits then come from
        its table (gaits.gait_table_for) unless ``gait_table`` is given. ``climb``: the robot is the
        climbing design (lls_sim.mujoco_model.climb_identification) and starts on that feedback's gait,
        with its yaw hold in the board's first plans. ``gait``: start on this gait instead (with
        ``stance`` planted). ``seed``: the robot's noise (None: a given ``sim`` keeps its own).
        ``initial_plans``: the servo's step-0 plans ({side: (stance, swing)}, the host's
        GaitController.initial_plans); default: those of a planner at the start gait.
        ``sample_decimation`` None: no sensor samples (a loop that needs none: the standalone runner)."""
        if sample_decimation is not None and int(sample_decimation) < 1:
            raise ValueError(f'sample_decimation must be >= 1 or None, got {sample_decimation!r}')
        if int(truth_decimation) < 1:
            raise ValueError(f'truth_decimation must be >= 1, got {truth_decimation!r}')
        if sim is None:
            design = RobotDesign(terrain=terrain)
            if climb is not None:
                from lls_sim.mujoco_model.climb_identification import ClimbDesign
                design = ClimbDesign(crank_length=climb.crank_length).robot(design, terrain.incline)
            sim = RobotSim(design, seed=0 if seed is None else seed)
        self.sim = sim
        design = self.sim.design
        if gait is not None:
            self.gait = gait
        elif climb is not None:
            self.gait = climb.gait()
        else:
            table = gait_table if gait_table is not None else gait_table_for(design.terrain, design.casters.gravity)
            self.gait = initial_gait(table, speed, controllers.speed_loop)     # ValueError outside the table
        self.sim.reset(seed, InitialState.from_gait(self.gait, stance=stance))
        self.sim.motors_enabled = False
        self._armed = False
        self.sample_decimation = None if sample_decimation is None else int(sample_decimation)
        self.truth_decimation = int(truth_decimation)     # ground truth with every N-th sample (else None)
        self.sample_schedule = SampleSchedule()     # every sample (want_samples: fewer)
        if initial_plans is None:   # the board's default plans: what the host's gait controller starts with
            host = replace(controllers, climb=climb) if climb is not None else controllers
            initial_plans = host.gait_controller(self.gait).initial_plans()
        s0 = self.sim.sensors()
        self.servo = GaitServo(controllers.servo_config(design.leg_geometry(), self.gait), s0.time, s0.position,
                               s0.contacts, initial_plans)
        self._inbox: collections.deque = collections.deque()
        self._samples: collections.deque = collections.deque(maxlen=1000)
        self._events: collections.deque = collections.deque(maxlen=1000)
        self._refusals: collections.deque = collections.deque(maxlen=1000)
        self._truths: collections.deque = collections.deque(maxlen=1000)
        self._latest: Optional[SensorSample] = None
        # The periods run in C (lls_plant's closed loop: the plant and this servo), sensed and stepped here.
        self._lib = pl.load()
        self._loop = pl.LoopC()
        self._loop_ref = ctypes.byref(self._loop)
        self._lib.lls_loop_init(self._loop_ref, self.sim._plant_ref, self.servo.state_address, 0)
        if self.sample_decimation is not None:
            self._sample(s0)

    # ------------------------------------------------------------------ plans and outputs
    @property
    def time(self) -> float:
        return self.sim.time

    def load_plan(self, plan: Plan) -> None:
        self._inbox.append(plan)

    def _load_queued(self, time: float) -> None:
        while self._inbox:
            plan = self._inbox.popleft()
            reason = self.servo.load(plan, time)
            if reason is not None:
                self._refusals.append(PlanRefusal(plan, reason))

    def poll(self) -> BackendUpdate:
        def drain(q):
            out = []
            while q:
                out.append(q.popleft())
            return tuple(out)
        return BackendUpdate(drain(self._samples), drain(self._events), drain(self._refusals),
                             drain(self._truths))

    def latest(self) -> Optional[SensorSample]:
        return self._latest

    def _sample(self, reading) -> None:
        sample = SensorSample(reading.time, reading.position, reading.velocity,
                              self.sim.applied_torque,      # a copy already
                              {s: self.servo.contact(s) for s in ('left', 'right')}, self.servo.step_index,
                              reading.yaw_rate)
        self._latest = sample
        self._samples.append(sample)
        due = (int(self._loop.period) // self.sample_decimation) % self.truth_decimation == 0
        self._truths.append(self.sim.truth_sample() if due else None)

    # ------------------------------------------------------------------ motors
    def arm(self) -> None:
        self._armed = True
        self.sim.motors_enabled = True

    def disarm(self) -> None:
        self._armed = False
        self.sim.motors_enabled = False

    @property
    def armed(self) -> bool:
        return self._armed

    # ------------------------------------------------------------------ one period
    def begin_period(self) -> Tuple:
        """Sense this period's switches and encoders; the servo's events (lift-offs first)."""
        while self._lib.lls_loop_begin(self._loop_ref) == pl.GYRO:
            self.sim.refill_gyro()
        events = leg_events(self._loop.events, self._loop.n_events)
        self._events.extend(events)
        return events

    def end_period(self) -> None:
        """Load the plans that came, command the joints from the servo, step the physics one period."""
        if not self._loop.begun:
            self.begin_period()
        if self._inbox:
            self._load_queued(self._loop.begun_time)
        self._lib.lls_loop_finish(self._loop_ref)          # the servo's setpoints, then the plant's period
        self.sim.after_steps()
        dec = self.sample_decimation
        if dec is not None and self._loop.period % dec == 0 and self.sample_schedule.wanted(self._loop.period // dec):
            self._sample(self.sim.sensors())

    def run_periods(self, count: int) -> Tuple[int, Tuple]:
        """Up to ``count`` whole periods in C (lls_loop_run), with no Python per period; (periods
        finished, events). Stops early at a period whose sensing gives events: that period stays begun
        (its events queued for poll and returned) for end_period to finish. The samples are taken as
        end_period takes them; plans queued (load_plan) go to the servo in the first period, stepped
        here as end_period steps it."""
        if self._loop.begun:
            raise RuntimeError('run_periods: a period is begun; finish it with end_period first')
        start = int(self._loop.period)
        if self._inbox and count > 0:       # the queued plans are loaded within a period begun here
            events = self.begin_period()
            if events:
                return 0, events
            self.end_period()
        events = self._run_in_c(start + count)
        return int(self._loop.period) - start, events

    def _run_in_c(self, stop: int) -> Tuple:
        """Periods in C until period ``stop`` (()) or one that senses events (begun; its events). C
        returns at each period that ends on a wanted sample (:attr:`sample_schedule`), which is taken
        here, and when the gyro's errors run out."""
        while True:
            sample_at = self._next_sample_period()
            status = self._lib.lls_loop_run(self._loop_ref, min(stop, sample_at), math.inf, NEVER, 0)
            self.sim.after_steps()
            if status == pl.GYRO:
                self.sim.refill_gyro()
            elif status == pl.STOP:
                if self._loop.period == sample_at:
                    self._sample(self.sim.sensors())
                if self._loop.period >= stop:
                    return ()
            else:
                events = leg_events(self._loop.events, self._loop.n_events)
                self._events.extend(events)
                return events

    def _next_sample_period(self) -> int:
        """The period after which the next wanted sample is taken (NEVER: none is)."""
        if self.sample_decimation is None:
            return NEVER
        k = self.sample_schedule.next_wanted(int(self._loop.period) // self.sample_decimation + 1)
        return NEVER if k is None else k * self.sample_decimation

    def want_samples(self, schedule: SampleSchedule) -> None:
        """Take only the samples ``schedule`` names from now on (the others are skipped)."""
        self.sample_schedule = schedule

    @property
    def period(self) -> int:
        """Control periods finished."""
        return int(self._loop.period)

    def snapshot(self) -> "BackendSnapshot":
        """The robot, the servo, the C loop and the queued plans now, between periods: :meth:`restore`
        makes this backend go on from here as it would have, to the bit (the samples and events not
        polled yet are not kept)."""
        if self._loop.begun:
            raise RuntimeError('snapshot: a period is begun; finish it with end_period first')
        return BackendSnapshot(self.sim.snapshot(), self.servo.snapshot(), bytes(self._loop), tuple(self._inbox),
                               self._armed)

    def restore(self, snap: "BackendSnapshot") -> None:
        """Back to :meth:`snapshot` ``snap`` of this backend."""
        self.sim.restore(snap.sim)
        self.servo.restore(snap.servo)
        ctypes.memmove(ctypes.addressof(self._loop), snap.loop, len(snap.loop))  # its pointers: this plant, servo
        self._inbox = collections.deque(snap.inbox)
        self.arm() if snap.armed else self.disarm()

    def ground_truth(self):
        return self.sim.ground_truth()

    def health(self) -> dict:
        out = {'backend': 'mujoco', 'gait_speed': f'{self.gait.speed:.3f}', 'sim_time': f'{self.sim.time:.3f}',
               'step_index': str(self.servo.step_index),
               'foot_grip': (str(self.sim.grip_loss) if self.sim.grip_loss is not None else
                             f'held: peak {self.sim.claws.peak:.2f} N of {self.sim.claws.grip_force:.2f} N')}
        out.update({k: str(v) for k, v in self.servo.health().items()})
        return out
