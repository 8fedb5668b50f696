"""The standalone runner: the MuJoCo robot run by the controller the nodes wrap, for a given time.

:func:`run` builds the robot (RobotSim) and :class:`lls_sim.mujoco_model.sim_loop.SimLoop`, the
lockstep bridge's wiring without ROS (MujocoBackend, BridgeCore, GaitController), sends the run's
speed and yaw-rate commands and pushes at their times, checks for a fall every 50 ms and logs the
ground truth. The gait (beta_des, omega, phase, step period, touch-down state) comes from the
rigid-body gait table of the running plane (:mod:`lls_sim.mujoco_model.gaits`).
"""
from __future__ import annotations

import math
import warnings
from dataclasses import dataclass
from typing import Optional

import numpy as np

from lls_control.brake_plan import BrakePlanTable
from lls_control.controller_config import ControllerConfig
from lls_control.gait_planner import GaitPlanner
from lls_control.gait_table import GaitPoint, GaitTable
from lls_description.motors import MotorSet

from .gaits import controllers_for, gait_for_speed, gait_table_for
from .robot_params import RobotDesign
from .robot_sim import RobotSim
from .sim_loop import EVENTS, SimLoop

#: fall checks: after every period with period % CHECK_EVERY == CHECK_PHASE
CHECK_EVERY, CHECK_PHASE = 50, 1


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
    loop = SimLoop(sim, gait, controllers, table=table, commanded=config.speed,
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
    per_period = rec is not None or bool(frame_every)     # else the periods run in C between stops
    while loop.period < n:
        k = loop.period
        while steps and sim.time >= steps[0][0]:
            _command(loop.host.planner, *steps.pop(0)[1:])
        if config.push is not None and not pushed and sim.time >= config.push.time:
            yaw = sim.data.qpos[2]
            f = config.push.impulse / config.push.duration
            sim.push((-f * math.sin(yaw), f * math.cos(yaw)), config.push.duration)
            pushed = True
        if per_period:
            sensed = bool(loop.tick())
            if rec is not None:
                rec.add(sim.ground_truth(), loop.references())
            if frame_every and k % frame_every == 0:
                frames.append(sim.data.qpos.copy())
        else:
            stop_time = min(steps[0][0] if steps else math.inf,
                            config.push.time if config.push is not None and not pushed else math.inf)
            sensed = loop.advance(n, stop_time, CHECK_EVERY, CHECK_PHASE) == EVENTS
        if sensed:
            last_event = sim.time
        if loop.period % CHECK_EVERY == CHECK_PHASE:
            failure = check_physical(sim, last_event)
            if failure:
                break
    wall = _time.perf_counter() - start
    return RunResult(config, gait, source, loop.events, rec.arrays() if rec else {}, bool(failure), failure, wall,
                     np.array(frames) if frames else None, loop.host.planner.regulator.scale, sim.claws.peak)
