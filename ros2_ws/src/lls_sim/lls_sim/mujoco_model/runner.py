"""The standalone closed loop: RobotSim driven by the controller classes the nodes will wrap.

:class:`ClosedLoop` wires, at 1 kHz like the robot::

    RobotSim.servo_inputs() --encoders, switches, gyro--> GaitServo (the board firmware's C servo)
        --events--> GaitController (the host's planner) --plans--> GaitServo
    GaitServo.command_into(setpoints) ; RobotSim.apply_batch ; RobotSim.step(1)

The node graph is a thin rewiring of the same objects.  The gait
(beta_des, omega, phase, step period, touch-down state) comes from the
rigid-body gait table (:class:`lls_control.gait_table.GaitTable`); if the
table file is not there, :data:`FIG7_GAIT` (the rigid-body model's periodic
gait of the paper's Fig. 7, computed with lls_sim.rigid_body) is used.
"""
from __future__ import annotations

import copy
import math
import warnings
from dataclasses import dataclass, field
from typing import Optional

import numpy as np

import ctypes

from lls_board.leg_servo import GaitServo, leg_events
from lls_control.brake_plan import BrakeParams, BrakePlanTable
from lls_control.climb_feedback import ClimbFeedback
from lls_control.contact_events import DebounceParams, LegEvent
from lls_control.crank_servo import CrankGains
from lls_control.gait_controller import GaitController
from lls_control.gait_planner import GaitPlanner
from lls_control.gait_table import GaitPoint, GaitTable
from lls_control.leg_angle_planner import GainSchedule, PlannerParams
from lls_control.heading_hold import HeadingHoldParams
from lls_control.speed_ramp import SpeedRamp
from lls_control.speed_regulator import SpeedLoopParams
from lls_control.speed_transition import TransitionParams
from lls_control.leg_servo import ServoConfig
from lls_control.plan_handover import DEFAULT_DELAY_PERIODS, PlanHandover
from lls_control.plan_making import StancePlanGains, SwingPlanGains
from lls_control.hip_servo import SwingGains
from lls_control.yaw_rate_command import YawRateCommand, YawRateLimits
from lls_plant import plant_library as pl

from lls_description.motors import MotorSet
from .robot_params import RobotDesign, TerrainParams
from .robot_sim import JOINT_NAMES, InitialState, RobotSim

SIDES = ("left", "right")
#: a check period no run reaches (ClosedLoop.advance without fall checks)
NEVER = 2**62

#: Periodic gait of the rigid-body model at (beta_des^TD, delta) = (1.04, 0.16), Section IV-A
#: parameters: lls_sim.rigid_body.periodic_gait.find_periodic_gait(ReturnMap(), 1.04, 0.16).
#: It reproduces Fig. 7's (v, theta, theta_dot) = (1.025, -0.021, -0.907).
FIG7_GAIT = GaitPoint(speed=1.0254638425869753, beta_des_td=1.04, beta_des_lo=0.9972748121960215,
                      omega=23.372705382113082, phase_td=0.0, step_period=0.15923876903384096,
                      delta=0.16, theta=-0.020596656331235287, theta_dot=-0.9072028034762524,
                      max_eig=float("nan"))


def gait_table_for(terrain: TerrainParams, g: float) -> GaitTable:
    """The gait table of the running plane: the shipped (level) one, or the rigid-body model's family on
    that incline (lls_sim.rigid_body.gait_table_builder.incline_gait_points; ValueError where it has none).
    Across the fall line it is the level table: there the legs steer apart (:func:`controllers_for`), and
    at the gait's speed the stride's crank rate differs from the level one by 0.5 % at 2 deg (23.37 ->
    23.49 rad/s for the 1.025 m/s gait, lls_sim.rigid_body.traverse); the robot was measured on it up to
    3 deg (docs/slopes.md)."""
    if terrain.level or not terrain.plane(g).along_fall_line:
        return GaitTable.default()
    from lls_sim.rigid_body.gait_table_builder import incline_gait_points

    return GaitTable(incline_gait_points(terrain.plane(g)))


def controllers_for(terrain: TerrainParams, g: float, controllers: ControllerConfig, gait: GaitPoint
                    ) -> ControllerConfig:
    """``controllers`` for the running plane: across the fall line the heading hold gets the rigid-body
    traverse's steer for ``gait`` as its feed-forward and an integral
    (lls_sim.rigid_body.traverse.traverse_hold); elsewhere, with the hold off (gain 0) or with
    ``controllers.traverse_steer`` False, unchanged."""
    if terrain.level or not controllers.traverse_steer:
        return controllers
    from dataclasses import replace

    from lls_sim.rigid_body.traverse import traverse_hold

    heading = traverse_hold(terrain.plane(g), gait, controllers.heading)
    return controllers if heading is controllers.heading else replace(controllers, heading=heading)


def gait_for_speed(speed: float, table: Optional[GaitTable] = None) -> tuple[GaitPoint, str]:
    """(gait, source): ``table``'s (default: the shipped table's) gait at table speed ``speed``, else
    FIG7_GAIT with a warning."""
    try:
        table = table if table is not None else GaitTable.default()
    except (FileNotFoundError, OSError, ValueError) as exc:
        warnings.warn(f"gait table unavailable ({exc}); using the Fig. 7 rigid-body gait "
                      f"(v = {FIG7_GAIT.speed:.3f} m/s) instead of {speed} m/s", stacklevel=2)
        return FIG7_GAIT, "fig7-fallback"
    lo, hi = table.speed_range
    if not lo <= speed <= hi:
        warnings.warn(f"speed {speed} m/s is outside the gait table's [{lo:.3f}, {hi:.3f}] m/s; "
                      "using the nearest end", stacklevel=2)
    return table.lookup(min(max(speed, lo), hi)), "gait-table"


@dataclass(frozen=True)
class ControllerConfig:
    """Parameters of the controllers, the speed loop, the speed transitions and ramp and the heading hold (each
    validated by its own dataclass)."""

    #: The robot's gains: scheduled by speed (lls_control.leg_angle_planner.GainSchedule); the paper's
    #: fixed (0.18, -0.02) is PlannerParams() (``lls_sim_run speeds --gains paper``).
    planner: PlannerParams = field(default_factory=lambda: PlannerParams(schedule=GainSchedule()))
    crank: CrankGains = field(default_factory=CrankGains)
    swing: SwingGains = field(default_factory=SwingGains)
    debounce: DebounceParams = field(default_factory=DebounceParams)
    speed_loop: SpeedLoopParams = field(default_factory=SpeedLoopParams)
    ramp: SpeedRamp = field(default_factory=SpeedRamp)
    transition: TransitionParams = field(default_factory=TransitionParams)
    #: planned braking into a step down (lls_control.brake_plan; its plans are for the level table)
    brake: BrakeParams = field(default_factory=BrakeParams)
    heading: HeadingHoldParams = field(default_factory=HeadingHoldParams)
    #: across the fall line, give the heading hold the rigid-body traverse's steer and an integral
    #: (:func:`controllers_for`); False keeps ``heading`` as it is (the proportional hold alone)
    traverse_steer: bool = True
    #: the climb's stride feedback and stance yaw hold (lls_control.climb_feedback; None: eq. 2 and the
    #: speed loop). Its gait replaces the table's; it is identified for one incline and crank.
    climb: Optional[ClimbFeedback] = None
    #: the yaw-rate command's clamp (lls_control.yaw_rate_command; None: the robot's measured range)
    yaw_rate_limits: Optional[YawRateLimits] = None

    def servo_config(self, design: RobotDesign, gait: GaitPoint) -> ServoConfig:
        """The board's configuration: the robot's eq. (1) geometry, the gait's step period, these gains."""
        return ServoConfig(design.leg.rest_length, design.leg.crank_length, gait.step_period,
                           self.crank, self.swing, self.debounce)

    def stance_plan_gains(self) -> StancePlanGains:
        return StancePlanGains(self.crank.kp, self.crank.kd, self.crank.reset_fraction)

    def swing_plan_gains(self) -> SwingPlanGains:
        return SwingPlanGains(self.swing.kp, self.swing.kd, self.swing.inertia_feedforward,
                              self.swing.recirculation_fraction)


class Recorder:
    """Preallocated 1 kHz log of ground truth and commands (analysis only)."""

    FIELDS = ("t", "x", "y", "yaw", "vx", "vy", "yaw_rate", "fx", "fy", "f_left", "f_right", "stance")

    def __init__(self, n: int):
        self.n = 0
        self.scalars = {k: np.zeros(n) for k in self.FIELDS}
        self.q = np.zeros((n, 4))
        self.qd = np.zeros((n, 4))
        self.tau = np.zeros((n, 4))
        self.current = np.zeros((n, 4))
        self.q_ref = np.zeros((n, 4))

    def add(self, gt, refs) -> None:
        i = self.n
        if i >= len(self.scalars["t"]):
            return
        s = self.scalars
        s["t"][i] = gt.time
        s["x"][i], s["y"][i] = gt.position
        s["yaw"][i] = gt.yaw
        s["vx"][i], s["vy"][i] = gt.velocity
        s["yaw_rate"][i] = gt.yaw_rate
        f = gt.leg_force_world["left"] + gt.leg_force_world["right"]
        s["fx"][i], s["fy"][i] = f
        s["f_left"][i] = gt.leg_force["left"]
        s["f_right"][i] = gt.leg_force["right"]
        s["stance"][i] = 1.0 if gt.stance == "left" else (-1.0 if gt.stance == "right" else 0.0)
        self.q[i] = gt.joint_position
        self.qd[i] = gt.joint_speed
        self.tau[i] = gt.joint_torque
        self.current[i] = gt.motor_current
        self.q_ref[i] = refs
        self.n += 1

    def arrays(self) -> dict:
        out = {k: v[: self.n] for k, v in self.scalars.items()}
        out.update(q=self.q[: self.n], qd=self.qd[: self.n], tau=self.tau[: self.n],
                   current=self.current[: self.n], q_ref=self.q_ref[: self.n])
        return out


class ClosedLoop:
    """RobotSim + the board's GaitServo + the host's GaitController, at 1 kHz, plans handed over at once.

    Each period: the servo senses the switches (events), the host answers
    each event with its plans, which the servo loads ``plan_delay`` periods
    later (lls_control.plan_handover, as the lockstep bridge does), the servo
    commands the joints, the physics steps. This is the lockstep bridge's
    hand-over without ROS.

    The periods run in C (lls_plant's closed loop: the plant and the firmware's
    servo): :meth:`tick` is one period with the host called from Python;
    :meth:`advance` runs whole periods in C until the host is needed (an event,
    a hand-over due) or the caller's stop, with no Python per period.
    """

    def __init__(self, sim: RobotSim, gait: GaitPoint, config: ControllerConfig = ControllerConfig(),
                 stance: str = "left", plan_delay: int = DEFAULT_DELAY_PERIODS,
                 table: Optional[GaitTable] = None, commanded: Optional[float] = None,
                 brake_plans: Optional[BrakePlanTable] = None):
        self.sim = sim
        self.handover = PlanHandover(plan_delay)
        self.gait = gait
        self.config = config
        sim.reset(state=InitialState.from_gait(gait, stance))
        planner = GaitPlanner(gait, config.planner, table, config.ramp, config.speed_loop,
                              geometry=sim.design.leg_geometry(), commanded=commanded, heading=config.heading,
                              transition=config.transition, brake_plans=brake_plans, brake=config.brake,
                              climb=config.climb, yaw_rate=YawRateCommand(config.yaw_rate_limits))
        self.host = GaitController(planner, config.stance_plan_gains(), config.swing_plan_gains())
        s0 = sim.sensors()
        self.servo = GaitServo(config.servo_config(sim.design, gait), s0.time, s0.position, s0.contacts,
                               self.host.initial_plans())
        self.events: list[LegEvent] = []
        self._lib = pl.load()
        self._loop = pl.LoopC()
        self._loop_ref = ctypes.byref(self._loop)
        self._lib.lls_loop_init(self._loop_ref, sim._plant_ref, self.servo.state_address, 0)

    @property
    def period(self) -> int:
        """Control periods finished."""
        return int(self._loop.period)

    def tick(self) -> list[LegEvent]:
        """One 1 ms control period (or the rest of one :meth:`advance` stopped at its events)."""
        loop, lib = self._loop, self._lib
        if not loop.begun:
            while lib.lls_loop_begin(self._loop_ref) == pl.GYRO:
                self.sim.refill_gyro()
        t, period = loop.begun_time, self.period
        events = leg_events(loop.events, loop.n_events)
        if events:
            self.handover.expect(period, events)
            for e in events:
                for plan in self.host.on_event(e):
                    plan = self.handover.offer(plan)
                    if plan is not None:
                        self.servo.load(plan, t)
            self.events.extend(events)
        if self.handover.due:
            for plan in self.handover.release(period)[0]:    # all made at once: none missing
                self.servo.load(plan, t)
        lib.lls_loop_finish(self._loop_ref)
        self.sim.after_steps()
        return list(events)

    def advance(self, stop_period: int, stop_time: float = math.inf, check_every: int = 50,
                check_phase: int = 1) -> int:
        """Whole periods in C until the host is needed or a stop: the loop's status (lls_plant's STOP:
        ``stop_period``, ``stop_time`` or a hand-over due reached, no period begun; EVENTS: a period is
        begun with events, finish it with :meth:`tick`; CHECK: a period ended after which
        period % check_every == check_phase, for the caller's fall checks)."""
        while True:
            due = min(self.handover.due.values()) if self.handover.due else stop_period
            status = self._lib.lls_loop_run(self._loop_ref, min(stop_period, due), stop_time, check_every,
                                            check_phase)
            self.sim.after_steps()
            if status != pl.GYRO:
                return status
            self.sim.refill_gyro()

    def run_until(self, stop_period: int) -> None:
        """Periods until ``stop_period`` is finished: in C, the host answering at events and hand-overs
        (no fall checks: :func:`run` makes those)."""
        while self.period < stop_period:
            status = self.advance(stop_period, check_every=NEVER, check_phase=NEVER - 1)
            if status == pl.EVENTS or (status == pl.STOP and self.period < stop_period):
                self.tick()

    def references(self) -> np.ndarray:
        return np.array(self.servo.references(self.sim.time))

    def snapshot(self) -> "LoopSnapshot":
        """The whole loop's state now, between periods (the robot, the board's servo, the host's planner
        and hand-over, the C loop): :meth:`restore` makes this loop go on from here as it would have,
        to the bit. Sweeps that share a start run it once (lls_sim.basin.mujoco_trial)."""
        host = copy.deepcopy({"host": self.host, "handover": self.handover, "events": self.events})
        return LoopSnapshot(self.sim.snapshot(), self.servo.snapshot(), bytes(self._loop), host)

    def restore(self, snap: "LoopSnapshot") -> None:
        """Back to :meth:`snapshot` ``snap`` of this loop."""
        self.sim.restore(snap.sim)
        self.servo.restore(snap.servo)
        ctypes.memmove(ctypes.addressof(self._loop), snap.loop, len(snap.loop))  # its pointers: this plant, servo
        host = copy.deepcopy(snap.host)
        self.host, self.handover, self.events = host["host"], host["handover"], host["events"]


@dataclass(frozen=True)
class LoopSnapshot:
    """A ClosedLoop's state between two periods (:meth:`ClosedLoop.snapshot`); restores into that loop."""

    sim: object              # robot_sim.SimSnapshot
    servo: bytes             # the firmware's lls_servo
    loop: bytes              # the C loop (lls_loop)
    host: dict               # deep copies of the host's planner, the hand-over and the events so far


@dataclass(frozen=True)
class PushSpec:
    """A lateral push: impulse [N s] along the body's left (+y_body) axis, applied over ``duration`` at ``time``."""

    time: float = 5.0
    impulse: float = 0.15
    duration: float = 0.02


@dataclass(frozen=True)
class RunConfig:
    speed: float = 1.0
    duration: float = 20.0
    seed: int = 0
    record: bool = True
    push: Optional[PushSpec] = None
    #: Speed commands during the run: ((time [s], speed [m/s]), ...), sent to the planner at those times.
    speed_steps: tuple = ()
    #: The commanded yaw rate [rad/s] (+ counter-clockwise) from the start, and its steps
    #: ((time [s], yaw rate [rad/s]), ...), sent to the planner at those times (lls_control.yaw_rate_command).
    yaw_rate: float = 0.0
    yaw_rate_steps: tuple = ()
    #: Store qpos snapshots for a video at this rate [frames/s] (0: none).
    video_fps: int = 0


@dataclass
class RunResult:
    config: RunConfig
    gait: GaitPoint
    gait_source: str
    events: list
    log: dict
    failed: bool
    failure: str
    wall_time: float
    frames: Optional[np.ndarray] = None
    #: The speed loop's table speed / command at the end (its feed-forward times what it learnt).
    speed_ratio: float = float("nan")
    #: The largest in-plane force a planted foot took [N]: the grip the run demanded of the claws.
    grip_peak: float = float("nan")

    @property
    def steps(self) -> list:
        from .metrics import step_metrics
        return step_metrics(self)


def check_physical(sim: RobotSim, last_event_time: float) -> str:
    """'' if the state is plausible, else a reason (fallen / non-physical)."""
    d = sim.data
    if sim.grip_loss is not None:
        return str(sim.grip_loss)
    if not np.all(np.isfinite(d.qpos)) or not np.all(np.isfinite(d.qvel)):
        return "non-finite state"
    gt_speed = math.hypot(d.qvel[0], d.qvel[1])
    if gt_speed > 5.0:
        return f"body speed {gt_speed:.2f} m/s > 5 m/s"
    if sim.time - last_event_time > 1.0:
        return "no stance change for 1 s (stalled)"
    if sim.time > 0.5 and gt_speed < 0.2:
        return f"body speed {gt_speed:.2f} m/s < 0.2 m/s (stalled)"
    if abs(d.qvel[2]) > 15.0:
        return f"yaw rate {d.qvel[2]:.1f} rad/s (spinning)"
    return ""


def _command(planner: GaitPlanner, kind: str, value: float) -> None:
    """Send a speed or yaw-rate command to the planner; warn once where it is clamped or refused."""
    outcome = planner.command_speed(value) if kind == "speed" else planner.command_yaw_rate(value)
    if outcome.value != "accepted":
        in_force = planner.commanded if kind == "speed" else planner.yaw_rate.value
        warnings.warn(f"{kind} command {value!r} {outcome.value}: {in_force:g} in force", stacklevel=3)


def run(config: RunConfig = RunConfig(), design: Optional[RobotDesign] = None,
        motors: Optional[MotorSet] = None, controllers: ControllerConfig = ControllerConfig(),
        gait: Optional[GaitPoint] = None, table: Optional[GaitTable] = None) -> RunResult:
    """Run the closed loop for ``config.duration`` seconds of robot time.

    The gaits come from ``table``, by default the one for the design's terrain (:func:`gait_table_for`);
    a given ``gait`` is run fixed (no table, no speed loop)."""
    import time as _time

    source = "given"
    sim = RobotSim(design, motors, seed=config.seed)
    if controllers.climb is not None:
        gait, source = controllers.climb.gait(), "climb-feedback"
    if gait is None:
        table = table if table is not None else gait_table_for(sim.design.terrain, sim.design.casters.gravity)
        gait, source = gait_for_speed(config.speed * controllers.speed_loop.feedforward_ratio(config.speed), table)
    table = table if source == "gait-table" else None
    controllers = controllers_for(sim.design.terrain, sim.design.casters.gravity, controllers, gait)
    braking = table is not None and sim.design.terrain.level and controllers.brake.enabled  # plans: level table
    loop = ClosedLoop(sim, gait, controllers, table=table, commanded=config.speed,
                      brake_plans=BrakePlanTable.default() if braking else None)
    n = int(round(config.duration / sim.design.numerics.control_dt))
    rec = Recorder(n) if config.record else None
    failure = ""
    last_event = 0.0
    pushed = False
    frames = []
    frame_every = int(round(1.0 / (config.video_fps * sim.design.numerics.control_dt))) if config.video_fps else 0
    start = _time.perf_counter()
    steps = sorted([(t, "speed", v) for t, v in config.speed_steps] +
                   [(t, "yaw_rate", r) for t, r in config.yaw_rate_steps])
    _command(loop.host.planner, "yaw_rate", config.yaw_rate)
    fast = rec is None and not frame_every      # nothing to record per period: the periods run in C
    while loop.period < n:
        k = loop.period
        while steps and sim.time >= steps[0][0]:
            _command(loop.host.planner, *steps.pop(0)[1:])
        if config.push is not None and not pushed and sim.time >= config.push.time:
            yaw = sim.data.qpos[2]
            f = config.push.impulse / config.push.duration
            sim.push((-f * math.sin(yaw), f * math.cos(yaw)), config.push.duration)
            pushed = True
        if fast:
            stop_time = min(steps[0][0] if steps else math.inf,
                            config.push.time if config.push is not None and not pushed else math.inf)
            status = loop.advance(n, stop_time)
            if status == pl.CHECK:
                failure = check_physical(sim, last_event)
                if failure:
                    break
            if status != pl.EVENTS and (status != pl.STOP or loop.period >= n or sim.time >= stop_time):
                continue        # the periods ran; the next is the caller's (or the run is over)
            k = loop.period     # a period begun with events, or a hand-over due: one period here
        if loop.tick():
            last_event = sim.time
        if rec is not None:
            rec.add(sim.ground_truth(), loop.references())
        if frame_every and k % frame_every == 0:
            frames.append(sim.data.qpos.copy())
        if k % 50 == 0:
            failure = check_physical(sim, last_event)
            if failure:
                break
    wall = _time.perf_counter() - start
    return RunResult(config, gait, source, loop.events, rec.arrays() if rec else {}, bool(failure), failure, wall,
                     np.array(frames) if frames else None, loop.host.planner.regulator.scale, sim.claws.peak)
