"""RobotSim: the distributed-mass robot as the sim bridge (and the standalone runner) sees it.

One call of :meth:`RobotSim.step` advances one 1 ms control period made of
several physics substeps, in C (the lls_plant package, ``plant.c``: this
module builds the model, resets it and reads its ground truth; the plant's
period runs without Python).  At the start of the period the latest impedance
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

import copy
import ctypes
import math
from dataclasses import dataclass, field
from typing import Iterable, Mapping, Optional, Sequence

import mujoco
import numpy as np

from lls_board import firmware_library as fw
from lls_control.conventions import CRANK_ANGLE_AT_TD, leg_angle_to_hip_angle
from lls_control.impedance import ImpedanceBatch, JointImpedance
from lls_plant import plant_library as pl

from .crank_slider import CrankSlider
from .foot_pin import ClawGrip, FootPin, GripLoss, StanceSwitch, StanceSwitchParams, StanceTransition
from .mjcf_builder import SIDES, build_model
from lls_description.motors import MotorArray, MotorSet, load_motors
from .robot_params import RobotDesign
from .sensors import EncoderParams, GroundTruth, JointEncoders, SensorReading, TruthSample, YawRateGyro

JOINT_NAMES = ("left_hip", "left_crank", "right_hip", "right_crank")
#: What of the model the plant changes as it runs (the pins' anchors, the stance damper, the actuators'
#: affine terms and drive envelope): a snapshot keeps it with the data.
MUTABLE_MODEL_FIELDS = ("eq_data", "tendon_damping", "actuator_biasprm", "actuator_forcerange")
#: RobotSim's own Python state as it runs (deep-copied into a snapshot)
MUTABLE_SIM_FIELDS = ("setpoints", "encoders", "gyro", "_rng", "transitions", "grip_loss", "_torque",
                      "_torque_stale")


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


@dataclass(frozen=True)
class SimSnapshot:
    """A RobotSim's state at one instant (:meth:`RobotSim.snapshot`); it restores into that RobotSim only."""

    owner: int                       # id() of the RobotSim
    data: mujoco.MjData
    model: dict                      # MUTABLE_MODEL_FIELDS: copies
    plant: bytes                     # the lls_plant struct
    python: dict                     # MUTABLE_SIM_FIELDS: deep copies
    gyro_block: Optional[np.ndarray]


class RobotSim:
    """The MuJoCo robot with motors, drive limits, casters, foot pins, encoders and contact switches."""

    def __init__(self, design: Optional[RobotDesign] = None, motors: Optional[MotorSet] = None,
                 seed: int = 0, motors_enabled: bool = True,
                 stance_switch: StanceSwitchParams = StanceSwitchParams(),
                 encoder: Optional[EncoderParams] = None, max_setpoint_age: float = 0.02):
        self.design = design if design is not None else RobotDesign()
        self.motors = motors if motors is not None else load_motors()
        self.model = build_model(self.design, self.motors)
        self.data = mujoco.MjData(self.model)
        self.kinematics = CrankSlider(self.design.leg.crank_length, self.design.leg.rod_length)
        self._substeps = int(round(self.design.numerics.control_dt / self.design.numerics.physics_dt))
        self._index_model()
        self._motors_enabled_at_start = motors_enabled
        self.setpoints = ImpedanceBatch(JOINT_NAMES)
        if not max_setpoint_age >= 0.0:
            raise ValueError(f"RobotSim max_setpoint_age must be >= 0 s, got {max_setpoint_age!r}")
        self.max_setpoint_age = float(max_setpoint_age)
        self._gear_motors = [self.motors.for_joint(n) for n in JOINT_NAMES]
        self._motor_array = MotorArray(self._gear_motors)
        self._pins = {side: FootPin(self.model, side) for side in SIDES}
        self._pin_eq = tuple((side, pin.eq_id) for side, pin in self._pins.items())
        self.encoders = JointEncoders(np.array([g.ratio for g in self._gear_motors]),
                                      encoder if encoder is not None else self.design.encoders)
        self.gyro = (YawRateGyro(self.design.gyro, self.design.numerics.control_dt, seed)
                     if self.design.gyro.enabled else None)
        self._build_plant(stance_switch)
        self.stance_switch = StanceSwitch(self._lib, self.plant, stance_switch)
        self.claws = ClawGrip(self.design.claws.grip_force, self.plant)
        #: the first slip of a foot (its claws let go: the stance is lost), or None
        self.grip_loss: Optional[GripLoss] = None
        self.transitions: list[StanceTransition] = []
        self._torque = np.zeros(len(JOINT_NAMES))
        self._torque_stale = False      # True after a step: _torque is read from actuator_force when asked
        self._rng = np.random.default_rng(seed)
        self._sensor_cache: Optional[SensorReading] = None
        self.motors_enabled = self._motors_enabled_at_start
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
        self._qpos, self._qvel = self.data.qpos, self.data.qvel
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

    def _build_plant(self, switch: StanceSwitchParams) -> None:
        """The plant's period in C (lls_plant), bound to this model and data, with the robot's constants."""
        m, numerics = self.model, self.design.numerics
        c = pl.PlantConfig()
        c.qpos_adr[:], c.dof_adr[:] = self._qadr_list, self._dadr_list
        c.root_qpos_adr[:], c.root_dof_adr[:] = self._root, self._root_dof
        c.pin_eq[:] = [self._pins[s].eq_id for s in SIDES]
        c.foot_body[:] = [self._foot_body[s] for s in SIDES]
        c.piston_qpos_adr[:] = [self._piston[s][0] for s in SIDES]
        c.damper_tendon[:] = [self._tendon[s] for s in SIDES]
        c.torso_body, c.substeps, c.damper_on_stance_only = self._torso, self._substeps, self._damper_total
        c.stiffness, c.damping = self._k, self._c
        c.caster_force, c.caster_speed_reg, c.caster_yaw_torque = (
            self._caster_force, self._caster_v_reg, self._caster_yaw_torque)
        c.on_time_age = 0.5 * numerics.physics_dt        # younger: on time (lockstep), age 0
        c.max_setpoint_age = self.max_setpoint_age
        c.arming_force, c.liftoff_force = switch.arming_force, switch.liftoff_force
        c.grip_force = self.design.claws.grip_force
        c.encoder_resolution[:] = self.encoders.resolution.tolist()
        for i, motor in enumerate(self._gear_motors):
            c.drive[i] = pl.Drive(motor.ratio, motor.motor.torque_constant, motor.motor.terminal_resistance,
                                  motor.drive.voltage, motor.drive.current, motor.torque_gain)
        self._lib = pl.load()
        self.plant = pl.PlantC()
        self._plant_ref = ctypes.byref(self.plant)
        self._lib.lls_plant_init(self._plant_ref, ctypes.byref(c), m._address, self.data._address,
                                 int(self.gyro is not None))
        #: the time of the sample each setpoint answers [s] (the plant's memory)
        self.setpoint_time = np.frombuffer(self.plant.setpoint_time, dtype=np.float64)
        #: the plant's setpoints, joint-major (position, velocity, effort, kp, kd per joint)
        self._plant_setpoints = np.frombuffer(self.plant.setpoint, dtype=np.float64).reshape(len(JOINT_NAMES), 5)
        self._gyro_block: Optional[np.ndarray] = None
        self._servo_input = fw.ServoInputC()
        self._gyro_value = ctypes.c_double()

    @property
    def motors_enabled(self) -> bool:
        """False: every joint gets zero torque (the board disarmed)."""
        return bool(self.plant.motors_enabled)

    @motors_enabled.setter
    def motors_enabled(self, enabled: bool) -> None:
        self.plant.motors_enabled = int(bool(enabled))

    def refill_gyro(self) -> None:
        """Give the plant the gyro's next block of errors (bias + noise, one per period)."""
        self._gyro_block = self.gyro.next_block()
        self._lib.lls_plant_set_gyro_errors(self._plant_ref, self._gyro_block.ctypes.data_as(
            ctypes.POINTER(ctypes.c_double)), len(self._gyro_block))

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
                self._lib.lls_plant_set_gyro_errors(self._plant_ref, None, 0)    # the next read draws anew
        state = state if state is not None else InitialState()
        m, d = self.model, self.data
        mujoco.mj_resetData(m, d)
        self.setpoints.clear()
        self._lib.lls_plant_reset(self._plant_ref)     # setpoints, their times, pushes, claws, gyro reading
        self.transitions = []
        self.grip_loss = None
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
        self.stance_switch.start(state.stance)          # pins the foot and sets the stance damper
        mujoco.mj_forward(m, d)
        self.encoders.reset(d.qpos[self._qadr], 0.0)
        self._sensor_cache = None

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

    # --- snapshots ------------------------------------------------------------------------
    def snapshot(self) -> "SimSnapshot":
        """This sim's whole state now (MuJoCo's data, what the plant changed in the model, the plant, the
        sensors' and commands' Python state), to :meth:`restore` into this same sim later."""
        return SimSnapshot(owner=id(self), data=copy.copy(self.data),
                           model={f: getattr(self.model, f).copy() for f in MUTABLE_MODEL_FIELDS},
                           plant=bytes(self.plant),
                           python=copy.deepcopy({f: getattr(self, f) for f in MUTABLE_SIM_FIELDS}),
                           gyro_block=self._gyro_block)

    def restore(self, snap: "SimSnapshot") -> None:
        """Back to the state of :meth:`snapshot` ``snap``, taken of this sim: the run goes on as it
        would have from there, to the bit."""
        if snap.owner != id(self):
            raise ValueError("a RobotSim snapshot restores only into the RobotSim it was taken of")
        mujoco.mj_copyData(self.data, self.model, snap.data)
        for f, values in snap.model.items():
            getattr(self.model, f)[:] = values
        ctypes.memmove(ctypes.addressof(self.plant), snap.plant, len(snap.plant))   # its pointers: this model and data
        for f, value in copy.deepcopy(snap.python).items():
            setattr(self, f, value)
        self._gyro_block = snap.gyro_block     # the block the plant points into (never written after)
        self._sensor_cache = None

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
        self._plant_setpoints[:] = self.setpoints.values.T

    def apply_batch(self, batch: ImpedanceBatch, stamp: Optional[float] = None) -> None:
        """Set every joint's setpoint from an ImpedanceBatch in JOINT_NAMES order (the servo's fast path).

        ``batch`` may be :attr:`setpoints` itself, written in place (GaitServo.command_into): then
        only the setpoints' sample time is set.
        """
        sp = self.setpoints
        if batch is not sp:
            sp.values[:] = batch.values
        self._plant_setpoints[:] = sp.values.T
        self.setpoint_time[:] = self.time if stamp is None else float(stamp)

    def apply_torques(self, torques: Mapping[str, float]) -> None:
        """Pure feed-forward torques (kp = kd = 0) for the named joints."""
        self.apply_impedance(JointImpedance(name, effort=float(tau)) for name, tau in torques.items())

    def push(self, force_xy: Sequence[float], duration: float, torque: float = 0.0) -> None:
        """Apply a world-frame force (Fx, Fy) [N] at the COM and a yaw torque [N m] for ``duration`` [s] from now."""
        p = self.plant
        p.push_force[0], p.push_force[1] = (float(f) for f in force_xy)
        p.push_torque = float(torque)
        p.push_until = self.time + float(duration)

    # --- stepping -------------------------------------------------------------------------
    def step(self, n: int = 1) -> list[StanceTransition]:
        """Advance ``n`` control periods (in C: lls_plant_step); returns the stance transitions that happened."""
        for _ in range(int(n)):
            self._lib.lls_plant_step(self._plant_ref)
        return self.after_steps()

    def after_steps(self) -> list[StanceTransition]:
        """Collect what the plant's periods did (stance transitions, a lost grip); call after stepping in C."""
        events = self.stance_switch.drain()
        if self.grip_loss is None:
            self.grip_loss = self.claws.loss()
        self._torque_stale = True       # the last substep's actuator_force, copied when asked for
        self.transitions.extend(events)
        self._sensor_cache = None
        return events

    def pin_force(self, side: str) -> tuple[float, float]:
        """In-plane force (x, y) [N] ``side``'s pin took in the last physics step, world frame (MuJoCo's sign,
        of the constraint on the foot); (0, 0) if it held none. Its magnitude is what the claws hold."""
        out = (ctypes.c_double * 2)()
        self._lib.lls_plant_pin_force(self._plant_ref, SIDES.index(side), out)
        return out[0], out[1]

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
        [rad/s] or None): what the leg servo reads each period (GaitServo.sense's arguments), from the
        plant (lls_plant_servo_input); cheaper than :meth:`sensors` (no rates, no SensorReading)."""
        inp = self._servo_input
        while not self._lib.lls_plant_servo_input(self._plant_ref, ctypes.byref(inp)):
            self.refill_gyro()
        return (inp.time, inp.position[:], {"left": bool(inp.contact[0]), "right": bool(inp.contact[1])},
                inp.yaw_rate if inp.has_yaw_rate else None)

    def _gyro_reading(self, now: float) -> Optional[float]:
        """The gyro's sample of this period (one noise draw per period, whoever asks first: the plant's
        lls_plant_gyro_reading), or None."""
        if self.gyro is None:
            return None
        while not self._lib.lls_plant_gyro_reading(self._plant_ref, ctypes.byref(self._gyro_value)):
            self.refill_gyro()
        return self._gyro_value.value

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
