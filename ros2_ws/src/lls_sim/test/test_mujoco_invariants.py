"""Invariants of the MuJoCo model, checked against independent computations.

- crank-slider: the slider position that comes out of MuJoCo's loop-closure
  constraint vs the closed-form s(alpha); the closed-form transmission ratio
  vs a finite difference of s; eq. (1) within the finite-rod bound r^2/(2L);
- foot pin: anchored where the foot is at touch-down (not at its compile-time pose);
- energy: motors off, damping 0, foot pinned -> kinetic + spring energy conserved;
- mirror: a right-stance start is the exact mirror image of a left-stance start;
- sensors: encoders within half a count of the truth, contact switches = pinned feet.
"""
import copy
import math

import mujoco
import numpy as np
import pytest

from lls_control.crank_trajectory import CrankProfile, rest_length
from lls_control.impedance import JointImpedance
from lls_sim.mujoco_model.crank_slider import CrankSlider
from lls_sim.mujoco_model.foot_pin import StanceSwitchParams
from lls_sim.mujoco_model.robot_params import RobotDesign
from lls_sim.mujoco_model.robot_sim import InitialState, RobotSim
from lls_sim.mujoco_model.gaits import FIG7_GAIT
from lls_sim.mujoco_model.sim_loop import SimLoop


def _jq(sim, name):
    return sim.model.jnt_qposadr[mujoco.mj_name2id(sim.model, mujoco.mjtObj.mjOBJ_JOINT, name)]


@pytest.fixture(scope="module")
def sim():
    return RobotSim(RobotDesign().replace(casters={"friction_coefficient": 0.0}))


def test_slider_position_from_the_loop_constraint_matches_closed_form(sim):
    """Drive the swing crank around one turn; MuJoCo solves the rod loop; compare with s(alpha)."""
    d = sim.design.leg
    cs = CrankSlider(d.crank_length, d.rod_length)
    sim.reset(state=InitialState(speed=0.0, stance="left"))
    qc, qs = _jq(sim, "right_crank"), _jq(sim, "right_slider")
    errors = []
    for k in range(1200):   # 1.2 s at ~5.2 rad/s: one turn
        sim.apply_impedance([JointImpedance("right_crank", position=math.pi / 2 + 5.2 * sim.time, velocity=5.2,
                                            kp=6.0, kd=0.12),
                             JointImpedance("right_hip", position=-2.0, kp=2.0, kd=0.05)])
        sim.step(1)
        if k > 20:
            s_mj = sim.data.qpos[qs] + d.crank_length + d.rod_length
            errors.append(abs(s_mj - cs.slider_position(sim.data.qpos[qc])))
    assert sim.data.qpos[qc] - math.pi / 2 > 2 * math.pi - 0.3      # really went around
    assert max(errors) < 2e-4                                         # 0.2 mm (soft constraint)


def test_transmission_ratio_is_the_derivative_of_slider_position():
    cs = CrankSlider(0.015, 0.05)
    a = np.linspace(0, 2 * math.pi, 50)
    h = 1e-6
    fd = (cs.slider_position(a + h) - cs.slider_position(a - h)) / (2 * h)
    assert np.allclose(cs.transmission_ratio(a), fd, atol=1e-8)


def test_rest_length_is_eq1_up_to_the_finite_rod_term():
    r, L, l0 = 0.015, 0.05, 0.14
    cs = CrankSlider(r, L)
    prof = CrankProfile(l0, r, omega=20.0, phase_td=0.0)
    t = np.linspace(0, 0.3, 200)
    alpha = prof.omega * t + math.pi / 2           # crank angle = eq. (1) phase + pi/2
    diff = cs.rest_length(alpha, l0) - rest_length(t, prof)
    assert np.max(np.abs(diff)) <= r * r / (2 * (L - r)) + 1e-12
    assert abs(cs.rest_length(math.pi / 2, l0) - l0) < 1e-12
    bump = L - math.sqrt(L * L - r * r)           # the finite-rod term at the dead centres
    assert cs.rest_length(math.pi, l0) == pytest.approx(l0 - r + bump, abs=1e-12)
    assert cs.rest_length(0.0, l0) == pytest.approx(l0 + r + bump, abs=1e-12)


def test_foot_is_pinned_where_it_touches_down():
    sim = RobotSim(RobotDesign())
    loop = SimLoop(sim, FIG7_GAIT)
    planted = None
    while planted is None:
        loop.tick()
        if sim.transitions:
            planted = sim.transitions[0]
    gt = sim.ground_truth()
    foot = gt.foot_position[planted.planted]
    assert np.linalg.norm(foot - planted.anchor[:2]) < 1e-3
    # The compile-time anchor (robot at the origin, qpos = 0) is nowhere near: 0.1 m of travel later.
    assert np.linalg.norm(planted.anchor[:2] - np.array([0.117, -0.06])) > 0.1
    # Held within 1 mm through the stance.
    drift = 0.0
    while len(sim.transitions) < 2:
        loop.tick()
        if sim.stance_switch.stance == planted.planted:
            drift = max(drift, np.linalg.norm(sim.ground_truth().foot_position[planted.planted] - planted.anchor[:2]))
    assert drift < 1e-3


def test_lift_off_at_zero_spring_force():
    sim = RobotSim(RobotDesign())
    loop = SimLoop(sim, FIG7_GAIT)
    while not sim.transitions:
        loop.tick()
    lifted = sim.transitions[0].lifted
    spring = -sim.design.leg.stiffness * sim.data.qpos[_jq(sim, f"{lifted}_piston")]
    # Released at the first physics step with spring force <= 0: at most one step's worth of
    # extension (~0.5 m/s * 0.5 ms) past zero, i.e. a tension below k * 2.5e-4 m ~ 0.08 N.
    assert -0.1 < spring <= 0.0 + 1e-9


def _pinned_stance_energy_drift(timeconst, dt=0.00025):
    """Peak-to-peak of kinetic + potential energy over one pinned, undamped, unpowered stance."""
    design = RobotDesign().replace(leg={"damping": 0.0}, casters={"friction_coefficient": 0.0},
                                   numerics={"physics_dt": dt, "constraint_timeconst": timeconst})
    sim = RobotSim(design, motors_enabled=False, stance_switch=StanceSwitchParams(arming_force=1e9))
    sim.model.opt.enableflags |= mujoco.mjtEnableBit.mjENBL_ENERGY
    sim.reset(state=InitialState.from_gait(FIG7_GAIT))
    assert sim.stance_switch.stance == "left"
    energies, compressions = [], []
    for _ in range(300):
        sim.step(1)
        mujoco.mj_energyPos(sim.model, sim.data)
        mujoco.mj_energyVel(sim.model, sim.data)
        energies.append(sim.data.energy[0] + sim.data.energy[1])
        compressions.append(-sim.data.qpos[_jq(sim, "left_piston")])
    c = np.array(compressions)
    # The stance proper: until the spring is back at rest (afterwards the pinned leg would be
    # stretched against the piston's end stop, an inelastic impact by design).
    end = int(np.argmax((c <= 0.0) & (np.arange(len(c)) > 5))) or len(c)
    assert end > 80 and c.max() > 0.01            # the spring really was loaded
    e = np.array(energies)[:end]
    return np.ptp(e), e[0], 0.5 * design.leg.stiffness * c.max() ** 2


def test_spring_mass_energy_is_conserved_with_motors_off_no_damping_foot_pinned():
    """What is lost is the soft constraints' dissipation: it halves with their time constant."""
    drift2, total, spring = _pinned_stance_energy_drift(0.002)
    drift1, _, _ = _pinned_stance_energy_drift(0.001)
    assert drift2 < 3e-3 * total                  # < 0.3 % of the mechanical energy
    assert drift2 < 0.1 * spring                  # and < 10 % of what went through the spring
    assert drift1 < 0.6 * drift2                  # vanishes with a stiffer constraint


def _trajectory(stance):
    # An exact gyro: its noise and bias are not mirrored, and the planner's heading hold steers on it.
    sim = RobotSim(RobotDesign().replace(gyro={"noise_density": 0.0, "bias": 0.0}))
    loop = SimLoop(sim, FIG7_GAIT, stance=stance)
    out = []
    for _ in range(700):
        loop.tick()
        g = sim.ground_truth()
        out.append([g.position[0], g.position[1], g.yaw, *g.joint_position])
    return np.array(out)


def test_left_and_right_strides_mirror_each_other():
    a, b = _trajectory("left"), _trajectory("right")
    assert np.allclose(a[:, 0], b[:, 0], atol=1e-9)           # x
    assert np.allclose(a[:, 1], -b[:, 1], atol=1e-9)          # y -> -y
    assert np.allclose(a[:, 2], -b[:, 2], atol=1e-9)          # yaw -> -yaw
    assert np.allclose(a[:, 3], -b[:, 5], atol=1e-9)          # left hip <-> -right hip
    assert np.allclose(a[:, 4], b[:, 6], atol=1e-9)           # crank angles equal (mirrored axes)


def test_encoders_within_half_a_count_and_contacts_are_the_pins():
    """Both readings: sensors() (observers) and servo_inputs() (the servo's 1 kHz path)."""
    sim = RobotSim(RobotDesign())
    loop = SimLoop(sim, FIG7_GAIT)
    errors = []
    for _ in range(400):
        loop.tick()
        s, g = sim.sensors(), sim.ground_truth()
        swing = "left" if g.stance == "right" else "right"
        assert np.all(np.abs(s.position - g.joint_position) <= 0.5 * sim.encoders.resolution + 1e-12)
        assert s.contacts[g.stance] and not s.contacts[swing]
        t, angles, contacts, yaw_rate = sim.servo_inputs()
        assert t == g.time
        assert np.all(np.abs(np.array(angles) - g.joint_position) <= 0.5 * sim.encoders.resolution + 1e-12)
        assert contacts == {g.stance: True, swing: False}
        assert yaw_rate == s.yaw_rate                   # one gyro sample per period, whoever reads it
        errors.append(yaw_rate - g.yaw_rate)
    # The gyro: the true rate plus its bias and white noise of std noise_density / sqrt(dt).
    p = sim.design.gyro
    sigma = p.noise_density / math.sqrt(sim.design.numerics.control_dt)
    assert abs(np.mean(errors) - p.bias) < 4 * sigma / math.sqrt(len(errors))
    assert 0.8 * sigma < np.std(errors) < 1.2 * sigma


def test_a_robot_without_gyro_reads_no_yaw_rate():
    sim = RobotSim(RobotDesign().replace(gyro={"enabled": False}))
    assert sim.servo_inputs()[3] is None and sim.sensors().yaw_rate is None


def test_hip_joint_angle_is_the_conventions_leg_angle_of_the_ground_truth_geometry():
    """beta from the encoders == beta from the world positions of hip and foot, via conventions.py."""
    from lls_control.conventions import angle_from_direction, hip_angle_to_leg_angle, ros_to_paper

    sim = RobotSim(RobotDesign())
    loop = SimLoop(sim, FIG7_GAIT)
    checked = 0
    for _ in range(800):
        for e in loop.tick():
            if e.kind.value != "touchdown":
                continue
            d = sim.data
            hip = d.xpos[sim.model.body(f"{e.side}_leg").id][:2]
            foot = sim.ground_truth().foot_position[e.side]
            yaw = d.qpos[2]
            # hip->foot in the body frame (REP-103), then in the paper's body frame (x right, y forward)
            c, s = np.cos(yaw), np.sin(yaw)
            w = foot - hip
            body = np.array([c * w[0] + s * w[1], -s * w[0] + c * w[1]])
            q_geometric = angle_from_direction(ros_to_paper(*body))
            beta_geometric = hip_angle_to_leg_angle(q_geometric, e.side, "td")
            beta_encoder = hip_angle_to_leg_angle(e.hip_angle, e.side, "td")
            assert beta_encoder == pytest.approx(beta_geometric, abs=0.01)
            assert 0.8 < beta_geometric < 1.3
            checked += 1
    assert checked >= 3



def test_actuator_torque_is_the_impedance_law_on_the_substep_state_clipped_to_the_drive():
    """MuJoCo's affine actuators apply impedance_torque(q, qd) of each substep, within the envelope.

    Setpoints are chosen so that one joint saturates (the left crank, far from its
    q_des) and the others do not; the reference torque is computed here from the
    state of the second substep of a period with impedance_torque and the drive
    envelope at the period's start, independently of the actuator parameters.
    """
    from lls_control.impedance import impedance_torque
    from lls_description.motors import MotorArray

    sim = RobotSim()
    sim.reset(state=InitialState.from_gait(FIG7_GAIT))
    cmds = [JointImpedance("left_hip", 1.0, 0.5, 0.001, 0.05, 0.002),
            JointImpedance("left_crank", 40.0, 20.0, 0.0, 5.0, 0.1),
            JointImpedance("right_hip", -2.0, -0.3, -0.002, 0.02, 0.001),
            JointImpedance("right_crank", 2.0, 23.0, 0.01, 0.3, 0.01)]
    sim.apply_impedance(cmds)
    sim.step(3)
    sim.apply_impedance(cmds)                        # fresh again: age 0, the law as written
    drives = MotorArray([sim.motors.for_joint(n) for n in sim.joint_names])
    qadr, dadr = sim._qadr, sim._dadr
    lo, hi = drives.torque_limits(sim.data.qvel[dadr].copy())
    before = copy.copy(sim.data)
    sim.step(1)                                      # one period (two substeps), in the plant's C
    # The state of the period's second substep, from the state before it: its first substep with the
    # period's actuator inputs and body forces, then the forces on that state.
    before.ctrl[:], before.xfrc_applied[:] = sim.data.ctrl, sim.data.xfrc_applied
    mujoco.mj_step(sim.model, before)
    mujoco.mj_forward(sim.model, before)
    q, qd = before.qpos[qadr].copy(), before.qvel[dadr].copy()
    law = np.array([impedance_torque(c, q[i], qd[i]) for i, c in enumerate(cmds)])
    expected = np.minimum(np.maximum(law, lo), hi)
    assert sim.substeps == 2
    assert np.allclose(sim.data.actuator_force, expected, rtol=1e-12, atol=1e-15)
    assert law[1] > hi[1] and expected[1] == hi[1]                        # the crank saturates
    assert np.all(np.abs(law[[0, 2, 3]] - expected[[0, 2, 3]]) < 1e-15)   # the others do not
    motors_off = RobotSim(motors_enabled=False)
    motors_off.apply_impedance(cmds)
    motors_off.step(1)
    assert np.all(motors_off.applied_torque == 0.0)


def test_the_applied_torque_is_the_last_substeps_actuator_force_and_zero_after_a_reset():
    sim = RobotSim(RobotDesign())
    loop = SimLoop(sim, FIG7_GAIT)
    for _ in range(50):
        loop.tick()
    force = sim.data.actuator_force.copy()        # MuJoCo's, after the period's last substep
    assert np.any(force != 0.0)
    assert np.array_equal(sim.applied_torque, force)
    assert np.array_equal(sim.ground_truth().joint_torque, force)
    sim.applied_torque[:] = 99.0                  # a copy: the caller cannot change the sim's
    assert np.array_equal(sim.applied_torque, force)
    loop.tick()
    assert np.array_equal(sim.applied_torque, sim.data.actuator_force)
    assert not np.array_equal(sim.applied_torque, force)
    sim.reset()
    assert np.all(sim.applied_torque == 0.0)


def test_a_late_setpoint_is_executed_advanced_along_its_velocity_by_its_age():
    """Real time: a setpoint whose sample is 2 ms old acts as q_des + qd_des 2 ms; on time, as written.

    The reference torque is computed here with impedance_torque at the state the
    forces are evaluated on; the age is capped at max_setpoint_age.
    """
    from lls_control.impedance import impedance_torque

    cmd = JointImpedance("left_crank", 1.0, 23.0, 0.0, 0.5, 0.01)   # inside the drive envelope
    for age, cap, expected_age in ((0.0, 0.02, 0.0), (0.002, 0.02, 0.002), (0.05, 0.02, 0.02)):
        sim = RobotSim(max_setpoint_age=cap)
        sim.reset(state=InitialState.from_gait(FIG7_GAIT))
        sim.step(2)
        sim.apply_impedance([cmd], stamp=sim.time - age)
        before = copy.copy(sim.data)
        sim.step(1)                      # the plant sets the actuators at the period's start, then steps
        before.ctrl[:] = sim.data.ctrl
        mujoco.mj_forward(sim.model, before)             # the forces on the period's first state
        i = sim.joint_names.index("left_crank")
        q, qd = before.qpos[sim._qadr[i]], before.qvel[sim._dadr[i]]
        assert before.actuator_force[i] == pytest.approx(impedance_torque(cmd, q, qd, expected_age), abs=1e-12)
        if expected_age:
            assert before.actuator_force[i] == pytest.approx(
                impedance_torque(cmd, q, qd) + cmd.kp * cmd.velocity * expected_age, abs=1e-12)
    with pytest.raises(ValueError, match="max_setpoint_age"):
        RobotSim(max_setpoint_age=-1.0)
