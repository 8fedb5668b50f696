"""RobotSim: the distributed-mass robot as the sim bridge (and the standalone runner) sees it.

One call of :meth:`RobotSim.step` advances one 1 ms control period made of
several physics substeps.  At the start of the period the latest impedance
setpoints go to MuJoCo's affine actuators in the form of
:func:`lls_control.impedance.impedance_affine` (its :func:`~lls_control.impedance.affine_terms`), so the law
tau = kp (q_des - q) + kd (qd_des - qd) + tau_ff is evaluated on the state of
every substep (as the motor board would, at its loop rate), clamped to each
motor's speed-dependent drive envelope (:mod:`.motors`, evaluated at the
joint speeds at the start of the period); the caster friction and any
external push on the body are set for the period.  After every substep the
release mechanism (:class:`.foot_pin.StanceSwitch`) swaps the pinned foot
when the stance leg's force returns to zero.  The sensors are sampled at the
end of each period.

Joint names: ``left_hip``, ``left_crank``, ``right_hip``, ``right_crank``;
foot contacts ``left``, ``right``.  World frame REP-103.
"""
from __future__ import annotations

import math
import operator
from dataclasses import dataclass, field
from typing import Iterable, Mapping, Optional, Sequence

import mujoco
import numpy as np

from lls_control.conventions import CRANK_ANGLE_AT_TD, leg_angle_to_hip_angle
from lls_control.impedance import ImpedanceBatch, JointImpedance, affine_terms

from .crank_slider import CrankSlider
from .foot_pin import ClawGrip, FootPin, GripLoss, StanceSwitch, StanceSwitchParams, StanceTransition
from .mjcf_builder import SIDES, build_model
from .motors import MotorArray, MotorSet, load_motors
from .robot_params import RobotDesign
from .sensors import EncoderParams, GroundTruth, JointEncoders, SensorReading, TruthSample, YawRateGyro

JOINT_NAMES = ("left_hip", "left_crank", "right_hip", "right_crank")


@dataclass(frozen=True)
class InitialState:
    """A touch-down state of the robot (REP-103 world), the start of ``stance``'s stance.

    ``hip_angle`` / ``crank_angle`` per side [rad] (hip: CCW from the body's
    +x to hip->foot; crank: alpha of :mod:`.crank_slider`), ``crank_rate`` per
    side [rad/s].  The stance foot is pinned where it is; joint rates of the
    stance leg are set so the foot starts at rest.
    """

    speed: float = 1.0
    heading: float = 0.0
    yaw: float = 0.0
    yaw_rate: float = 0.0
    stance: str = "left"
    hip_angle: Mapping[str, float] = field(default_factory=lambda: {"left": 1.04, "right": -(math.pi - 1.04)})
    crank_angle: Mapping[str, float] = field(default_factory=lambda: {"left": CRANK_ANGLE_AT_TD,
                                                                      "right": CRANK_ANGLE_AT_TD})
    crank_rate: Mapping[str, float] = field(default_factory=lambda: {"left": 0.0, "right": 0.0})

    @classmethod
    def from_gait(cls, gait, stance: str = "left") -> "InitialState":
        """The touch-down state of a :class:`lls_control.gait_table.GaitPoint` (a left stance).

        Paper frame -> REP-103: theta and theta_dot are the yaw and yaw rate
        (both CCW from the forward axis); the gait's delta is measured from the
        body axis (lls_control.conventions), so the world heading of the
        velocity is theta + delta.  A right-stance start is the mirror image.
        """
        s = 1.0 if stance == "left" else -1.0
        other = "right" if stance == "left" else "left"
        return cls(
            speed=gait.speed, heading=s * (gait.theta + gait.delta), yaw=s * gait.theta,
            yaw_rate=s * gait.theta_dot,
            stance=stance,
            hip_angle={stance: leg_angle_to_hip_angle(gait.beta_des_td, stance, "td"),
                       other: leg_angle_to_hip_angle(gait.beta_des_lo, other, "lo")},
            crank_angle={stance: gait.phase_td + math.pi / 2.0,
                         other: gait.phase_td + math.pi / 2.0 + gait.omega * gait.step_period},
            crank_rate={stance: gait.omega, other: gait.omega},
        )


class RobotSim:
    """The MuJoCo robot with motors, drive limits, casters, foot pins, encoders and contact switches."""

    def __init__(self, design: Optional[RobotDesign] = None, motors: Optional[MotorSet] = None,
                 seed: int = 0, motors_enabled: bool = True,
                 stance_switch: StanceSwitchParams = StanceSwitchParams(),
                 encoder: EncoderParams = EncoderParams(), max_setpoint_age: float = 0.02):
        self.design = design if design is not None else RobotDesign()
        self.motors = motors if motors is not None else load_motors()
        self.motors_enabled = motors_enabled
        self.model = build_model(self.design, self.motors)
        self.data = mujoco.MjData(self.model)
        self.kinematics = CrankSlider(self.design.leg.crank_length, self.design.leg.rod_length)
        self._substeps = int(round(self.design.numerics.control_dt / self.design.numerics.physics_dt))
        self._index_model()
        self.setpoints = ImpedanceBatch(JOINT_NAMES)
        self.setpoint_time = [0.0] * len(JOINT_NAMES)   # time of the sample each setpoint answers [s]
        if not max_setpoint_age >= 0.0:
            raise ValueError(f"RobotSim max_setpoint_age must be >= 0 s, got {max_setpoint_age!r}")
        self.max_setpoint_age = float(max_setpoint_age)
        self._on_time_age = 0.5 * self.design.numerics.physics_dt   # younger: on time (lockstep), age 0
        self._gear_motors = [self.motors.for_joint(n) for n in JOINT_NAMES]
        self._motor_array = MotorArray(self._gear_motors)
        self._pins = {side: FootPin(self.model, side) for side in SIDES}
        self._pin_eq = tuple((side, pin.eq_id) for side, pin in self._pins.items())
        self._left_eq, self._right_eq = self._pins["left"].eq_id, self._pins["right"].eq_id
        self.stance_switch = StanceSwitch(self._pins, stance_switch)
        self.claws = ClawGrip(self.design.claws.grip_force)
        #: the first slip of a foot (its claws let go: the stance is lost), or None
        self.grip_loss: Optional[GripLoss] = None
        self.encoders = JointEncoders(np.array([g.ratio for g in self._gear_motors]), encoder)
        self.gyro = (YawRateGyro(self.design.gyro, self.design.numerics.control_dt, seed)
                     if self.design.gyro.enabled else None)
        self.transitions: list[StanceTransition] = []
        self._push_force = np.zeros(2)
        self._push_torque = 0.0
        self._push_until = -1.0
        self._torque = np.zeros(len(JOINT_NAMES))
        self._torque_stale = False      # True after a step: _torque is read from actuator_force when asked
        self._rng = np.random.default_rng(seed)
        self._sensor_cache: Optional[SensorReading] = None
        self._gyro_time = math.nan
        self._gyro_value = 0.0
        self.reset(seed)

    # --- model bookkeeping ------------------------------------------------------------
    def _jid(self, name: str) -> int:
        j = mujoco.mj_name2id(self.model, mujoco.mjtObj.mjOBJ_JOINT, name)
        if j < 0:
            raise ValueError(f"model has no joint {name!r}")
        return j

    def _index_model(self) -> None:
        m = self.model
        self._qadr = np.array([m.jnt_qposadr[self._jid(n)] for n in JOINT_NAMES])
        self._qadr_list = self._qadr.tolist()
        self._dadr = np.array([m.jnt_dofadr[self._jid(n)] for n in JOINT_NAMES])
        self._dadr_list = self._dadr.tolist()
        self._root = [m.jnt_qposadr[self._jid(n)] for n in ("root_x", "root_y", "root_yaw")]
        self._root_dof = [m.jnt_dofadr[self._jid(n)] for n in ("root_x", "root_y", "root_yaw")]
        self._leg_q = {}
        for side in SIDES:
            self._leg_q[side] = {
                j: (m.jnt_qposadr[self._jid(f"{side}_{j}")], m.jnt_dofadr[self._jid(f"{side}_{j}")])
                for j in ("hip", "crank", "rod_pivot", "slider", "piston")}
        actuators = tuple(mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_ACTUATOR, i) for i in range(m.nu))
        if actuators != JOINT_NAMES:
            raise ValueError(f"actuators {actuators} must be the joints {JOINT_NAMES} in that order")
        # Views into MuJoCo's buffers, made once (each attribute access builds a new view).
        self._actuator_views = (self.data.ctrl, m.actuator_biasprm, m.actuator_forcerange)
        self._qpos, self._qvel = self.data.qpos, self.data.qvel
        self._eq_active = self.data.eq_active
        self._joint_angles = operator.itemgetter(*self._qadr_list)   # JOINT_NAMES' entries of a qpos list
        self._actuator_force = self.data.actuator_force
        self._torso = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, "torso")
        self._torso_force = self.data.xfrc_applied[self._torso]       # a view of the torso's row
        self._foot_body = {s: mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, f"{s}_foot") for s in SIDES}
        self._leg_body = {s: mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, f"{s}_leg") for s in SIDES}
        self._piston = {s: self._leg_q[s]["piston"] for s in SIDES}
        leg = self.design.leg
        self._k, self._c = leg.stiffness, leg.damping
        self._damper_total = leg.damper_on == "total"
        self._tendon = {s: mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_TENDON, f"{s}_leg_damper") for s in SIDES}
        cas = self.design.casters
        normal = cas.gravity * math.cos(self.design.terrain.incline)   # the plane's normal load per kg
        self._caster_force = cas.friction_coefficient * self.design.total_mass * normal
        self._caster_v_reg = cas.regularisation_speed
        self._caster_yaw_torque = self._caster_force * cas.yaw_radius

    # --- state --------------------------------------------------------------------------
    @property
    def time(self) -> float:
        return float(self.data.time)

    @property
    def substeps(self) -> int:
        """Physics steps per control period."""
        return self._substeps

    @property
    def rng(self) -> np.random.Generator:
        return self._rng

    @property
    def joint_names(self) -> tuple:
        return JOINT_NAMES

    def reset(self, seed: Optional[int] = None, state: Optional[InitialState] = None) -> None:
        """Back to t = 0 in ``state`` (default: a 1 m/s left touch-down); clears setpoints and pushes.

        The physics is deterministic; ``seed`` re-seeds :attr:`rng`, the generator any
        noise model (none is modelled yet: encoders quantise, contacts are exact) must use.
        """
        if seed is not None:
            self._rng = np.random.default_rng(seed)
            if self.gyro is not None:
                self.gyro.reseed(seed)
        state = state if state is not None else InitialState()
        m, d = self.model, self.data
        mujoco.mj_resetData(m, d)
        self.setpoints.clear()
        self.setpoint_time[:] = [0.0] * len(JOINT_NAMES)
        self.transitions = []
        self.claws.reset()
        self.grip_loss = None
        self._push_until = -1.0
        self._torque[:] = 0.0
        self._torque_stale = False
        qa = self._root
        d.qpos[qa[2]] = state.yaw
        for side in SIDES:
            self._set_leg_configuration(side, state.hip_angle[side], state.crank_angle[side])
        mujoco.mj_forward(m, d)
        # Body velocity, then the stance leg's joint rates that keep its foot at rest.
        da = self._root_dof
        d.qvel[da[0]] = state.speed * math.cos(state.heading)
        d.qvel[da[1]] = state.speed * math.sin(state.heading)
        d.qvel[da[2]] = state.yaw_rate
        for side in SIDES:
            self._set_crank_rate(side, state.crank_angle[side], state.crank_rate[side])
        self._zero_foot_velocity(state.stance)
        mujoco.mj_forward(m, d)
        self.stance_switch.start(d, state.stance)
        self._set_stance_damper(state.stance)
        mujoco.mj_forward(m, d)
        self.encoders.reset(d.qpos[self._qadr], 0.0)
        self._sensor_cache = None
        self._gyro_time = math.nan

    def _set_leg_configuration(self, side: str, hip: float, crank: float) -> None:
        d, q = self.data, self._leg_q[side]
        cs = self.kinematics
        d.qpos[q["hip"][0]] = hip
        d.qpos[q["crank"][0]] = crank
        d.qpos[q["rod_pivot"][0]] = float(cs.rod_angle(crank)) - crank
        d.qpos[q["slider"][0]] = float(cs.slider_position(crank)) - (cs.crank_length + cs.rod_length)
        d.qpos[q["piston"][0]] = 0.0

    def _set_crank_rate(self, side: str, crank: float, rate: float) -> None:
        d, q, cs = self.data, self._leg_q[side], self.kinematics
        d.qvel[q["crank"][1]] = rate
        r, L = cs.crank_length, cs.rod_length
        # d/dt of rod_angle(alpha) - alpha, and of the slider position.
        drod = -(r * math.cos(crank) / L) / math.sqrt(1.0 - (r * math.sin(crank) / L) ** 2)
        d.qvel[q["rod_pivot"][1]] = (drod - 1.0) * rate
        d.qvel[q["slider"][1]] = float(cs.transmission_ratio(crank)) * rate

    def _zero_foot_velocity(self, side: str) -> None:
        """Solve the stance leg's hip and piston rates so its foot velocity is zero."""
        m, d = self.model, self.data
        jacp = np.zeros((3, m.nv))
        mujoco.mj_jacBody(m, d, jacp, None, self._foot_body[side])
        cols = [self._leg_q[side]["hip"][1], self._leg_q[side]["piston"][1]]
        rest = [i for i in range(m.nv) if i not in cols]
        rhs = -jacp[:2, rest] @ d.qvel[rest]
        d.qvel[cols] = np.linalg.solve(jacp[:2, cols], rhs)

    # --- commands -------------------------------------------------------------------------
    def apply_impedance(self, commands: Iterable[JointImpedance], stamp: Optional[float] = None) -> None:
        """Set impedance setpoints by joint name; joints not named keep their last setpoint.

        ``stamp`` [s]: the time of the sample the commands were computed from
        (None: now). A setpoint applied later than its sample (real time: it
        was in flight) is executed advanced along its velocity by its age, at
        most ``max_setpoint_age``, as the board does (lls_control.impedance.impedance_affine).
        """
        commands = list(commands)
        self.setpoints.update(commands)
        t = self.time if stamp is None else float(stamp)
        for c in commands:
            self.setpoint_time[self.setpoints.index(c.name)] = t

    def apply_batch(self, batch: ImpedanceBatch, stamp: Optional[float] = None) -> None:
        """Set every joint's setpoint from an ImpedanceBatch in JOINT_NAMES order (the servo's fast path).

        ``batch`` may be :attr:`setpoints` itself, written in place (GaitServo.command_into): then
        only the setpoints' sample time is set.
        """
        sp = self.setpoints
        if batch is not sp:
            sp.position[:], sp.velocity[:], sp.effort[:], sp.kp[:], sp.kd[:] = (
                batch.position, batch.velocity, batch.effort, batch.kp, batch.kd)
        when = self.time if stamp is None else float(stamp)
        st = self.setpoint_time                # four joints (JOINT_NAMES): no list built per period
        st[0] = st[1] = st[2] = st[3] = when

    def apply_torques(self, torques: Mapping[str, float]) -> None:
        """Pure feed-forward torques (kp = kd = 0) for the named joints."""
        self.apply_impedance(JointImpedance(name, effort=float(tau)) for name, tau in torques.items())

    def push(self, force_xy: Sequence[float], duration: float, torque: float = 0.0) -> None:
        """Apply a world-frame force (Fx, Fy) [N] at the COM and a yaw torque [N m] for ``duration`` [s] from now."""
        self._push_force = np.asarray(force_xy, float).copy()
        self._push_torque = float(torque)
        self._push_until = self.time + float(duration)

    # --- stepping -------------------------------------------------------------------------
    def step(self, n: int = 1) -> list[StanceTransition]:
        """Advance ``n`` control periods; returns the stance transitions that happened."""
        events = []
        m, d = self.model, self.data
        for _ in range(int(n)):
            self._actuate()
            self._apply_body_forces()
            for _ in range(self._substeps):
                mujoco.mj_step(m, d)
                if self.stance_switch.stance is not None:
                    self._check_grip()
                event = self.stance_switch.update(d.time, d, self._spring_forces())
                if event is not None:
                    self._set_stance_damper(event.planted)
                    events.append(event)
        self._torque_stale = True       # the last substep's actuator_force, copied when asked for
        self.transitions.extend(events)
        self._sensor_cache = None
        return events

    def _check_grip(self) -> None:
        """The stance foot's claws against the force its pin took in this step: past the grip the foot
        slips, both feet are free (the stance is lost) and :attr:`grip_loss` says when and how much."""
        d = self.data
        loss = self.claws.check(d.time, d, self._pins[self.stance_switch.stance])
        if loss is not None:
            self.stance_switch.release_all(d)
            self.grip_loss = loss

    def _actuate(self) -> None:
        """The latest setpoints and the drive envelope into MuJoCo's actuators, for one period.

        Plain floats over the four joints: numpy's per-call cost on 4-element arrays was most of
        a period's Python (60-90 us of 160 here, about 25 us now).
        """
        ctrl, bias, limits = self._actuator_views
        if not self.motors_enabled:
            ctrl[:] = bias[:, 1] = bias[:, 2] = limits[:, 0] = limits[:, 1] = 0.0
            return
        now, sp, n = self.data.time, self.setpoints.buffer, self.setpoints.size
        qvel, drives = self._qvel.tolist(), self._motor_array
        on_time, max_age = self._on_time_age, self.max_setpoint_age
        offset, slope_q, slope_qd, lo, hi = [], [], [], [], []
        for i, (stamp, dof) in enumerate(zip(self.setpoint_time, self._dadr_list)):
            age = now - stamp
            age = 0.0 if age < on_time else min(age, max_age)     # on time (lockstep): the law as written
            terms = affine_terms(sp[i], sp[n + i], sp[2 * n + i], sp[3 * n + i], sp[4 * n + i], age)
            offset.append(terms[0])
            slope_q.append(terms[1])
            slope_qd.append(terms[2])
            low, high = drives.joint_torque_limits(i, qvel[dof])
            lo.append(low)
            hi.append(high)
        ctrl[:], bias[:, 1], bias[:, 2], limits[:, 0], limits[:, 1] = offset, slope_q, slope_qd, lo, hi

    def _set_stance_damper(self, stance: str) -> None:
        """With damper_on = 'total' the hip-to-foot damper acts on the stance leg only."""
        if self._damper_total:
            for side, tid in self._tendon.items():
                self.model.tendon_damping[tid] = self._c if side == stance else 0.0

    def _apply_body_forces(self) -> None:
        """Caster friction (regularised Coulomb, force and yaw torque) and any external push."""
        d = self.data
        qvel = self._qvel
        vx, vy, wz = float(qvel[self._root_dof[0]]), float(qvel[self._root_dof[1]]), float(qvel[self._root_dof[2]])
        speed = math.hypot(vx, vy)
        scale = self._caster_force / max(speed, self._caster_v_reg)
        fx, fy = -scale * vx, -scale * vy
        tz = -self._caster_yaw_torque * wz / max(abs(wz), self._caster_v_reg / 0.05)
        if d.time < self._push_until:
            fx += self._push_force[0]
            fy += self._push_force[1]
            tz += self._push_torque
        xf = self._torso_force
        xf[0], xf[1], xf[5] = fx, fy, tz

    def _spring_forces(self) -> dict:
        """Compressive spring force of each leg [N]; lift-off is at its zero (rigid-body convention)."""
        qpos, k = self._qpos, self._k
        return {side: -k * float(qpos[qa]) for side, (qa, _) in self._piston.items()}

    def _leg_forces(self) -> dict:
        """Compressive leg force, spring + damper [N]."""
        d, m = self.data, self.model
        out = {}
        for side, (qa, da) in self._piston.items():
            if self._damper_total:
                damper = -m.tendon_damping[self._tendon[side]] * d.ten_velocity[self._tendon[side]]
            else:
                damper = -self._c * d.qvel[da]
            out[side] = float(-self._k * d.qpos[qa] + damper)
        return out

    # --- outputs --------------------------------------------------------------------------
    def sensors(self) -> SensorReading:
        """Encoders (quantised angles, differenced rates) and contact switches at the current time."""
        if self._sensor_cache is None:
            d, now = self.data, self.time
            pos, vel = self.encoders.sample(d.qpos[self._qadr], now)       # fancy indexing copies
            eq = d.eq_active
            contacts = {side: bool(eq[i]) for side, i in self._pin_eq}    # FootPin.is_pinned, inlined
            self._sensor_cache = SensorReading(now, JOINT_NAMES, pos, vel, contacts, self._gyro_reading(now))
        return self._sensor_cache

    def servo_inputs(self) -> tuple:
        """(time [s], encoder angles [rad] in JOINT_NAMES order, {side: contact switch}, gyro yaw rate
        [rad/s] or None): what the leg servo reads each period (GaitServo.sense's arguments); cheaper
        than :meth:`sensors` (no rates, no SensorReading)."""
        eq = self._eq_active.tolist()     # plain floats and ints: cheaper than numpy indexing
        now = self.data.time
        return (now, self.encoders.angles(self._joint_angles(self._qpos.tolist())),
                {"left": eq[self._left_eq] != 0, "right": eq[self._right_eq] != 0}, self._gyro_reading(now))

    def _gyro_reading(self, now: float) -> Optional[float]:
        """The gyro's sample of this period (MuJoCo time ``now``; one noise draw per period, whoever asks
        first), or None."""
        if self.gyro is None:
            return None
        if self._gyro_time != now:
            self._gyro_time = now
            self._gyro_value = self.gyro.read(self._qvel.item(self._root_dof[2]))
        return self._gyro_value

    @property
    def applied_torque(self) -> np.ndarray:
        """Joint torques [N m] of the last substep (after the drive limits), JOINT_NAMES order.

        The actuators are in JOINT_NAMES order (mjcf_builder), so this is MuJoCo's actuator_force.
        """
        return self._last_torque().copy()

    def _last_torque(self) -> np.ndarray:
        """The last substep's joint torques (MuJoCo's actuator_force, copied at the first ask after a step)."""
        if self._torque_stale:
            self._torque[:] = self._actuator_force
            self._torque_stale = False
        return self._torque

    def _leg_force_world(self, forces: dict) -> tuple:
        """({side: (Fx, Fy) of the leg on the body [N], world}, {side: foot (x, y) [m]}): pushes along the leg.

        Plain floats (the bridge takes it with every ground-truth sample)."""
        xpos, eq = self.data.xpos, self.data.eq_active
        force_world, feet = {}, {}
        for side, eq_id in self._pin_eq:
            hx, hy = xpos[self._leg_body[side], :2].tolist()
            fx, fy = xpos[self._foot_body[side], :2].tolist()
            feet[side] = (fx, fy)
            if eq[eq_id]:             # pinned: the compressed leg pushes the body away from the foot
                scale = -forces[side] / max(math.hypot(fx - hx, fy - hy), 1e-12)
                force_world[side] = (scale * (fx - hx), scale * (fy - hy))
            else:
                force_world[side] = (0.0, 0.0)
        return force_world, feet

    def truth_sample(self) -> TruthSample:
        """What the bridge publishes of the ground truth (TruthSample: plain floats)."""
        d = self.data
        forces = self._leg_forces()
        force_world, _ = self._leg_force_world(forces)
        q, v = d.qpos, d.qvel
        return TruthSample(self.time, float(q[self._root[0]]), float(q[self._root[1]]), float(q[self._root[2]]),
                           float(v[self._root_dof[0]]), float(v[self._root_dof[1]]), float(v[self._root_dof[2]]),
                           force_world, forces, self.stance_switch.stance)

    def ground_truth(self) -> GroundTruth:
        d = self.data
        forces = self._leg_forces()
        force_world, feet = self._leg_force_world(forces)
        qd = d.qvel[self._dadr].copy()
        current = self._motor_array.current(self._last_torque())
        return GroundTruth(
            time=self.time,
            position=np.array([d.qpos[self._root[0]], d.qpos[self._root[1]]]),
            yaw=float(d.qpos[self._root[2]]),
            velocity=np.array([d.qvel[self._root_dof[0]], d.qvel[self._root_dof[1]]]),
            yaw_rate=float(d.qvel[self._root_dof[2]]),
            leg_force={s: float(f) for s, f in forces.items()},
            leg_force_world={side: np.array(f) for side, f in force_world.items()},
            foot_position={side: np.array(xy) for side, xy in feet.items()},
            stance=self.stance_switch.stance,
            joint_names=JOINT_NAMES,
            joint_position=d.qpos[self._qadr].copy(),
            joint_speed=qd,
            joint_torque=self._last_torque().copy(),
            motor_current=current,
        )

    def leg_length(self, side: str) -> float:
        """Hip -> foot distance [m] (ground truth)."""
        d = self.data
        return float(np.linalg.norm(d.xpos[self._foot_body[side]][:2] - d.xpos[self._leg_body[side]][:2]))
