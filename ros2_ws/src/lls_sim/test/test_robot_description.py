"""The URDF of /robot_description against the MJCF as MuJoCo compiles it, and the robot_state node's
transforms (lls_sim.robot_frames) against kinematics worked by hand and against MuJoCo's own.

The URDF is read with xml.etree, the MJCF through mujoco.MjModel (body_pos, jnt_axis, geom_size ...):
two readings that share no code with the generators' tree.
"""
import math
import xml.etree.ElementTree as ET

import mujoco
import numpy as np
import pytest

from lls_sim.mujoco_model.climb_identification import ClimbDesign
from lls_sim.mujoco_model.mjcf_builder import build_mjcf, robot_tree
from lls_description.motors import load_motors
from lls_sim.mujoco_model.robot_params import RobotDesign, load_design
from lls_sim.mujoco_model.urdf_builder import build_urdf
from lls_sim.robot_frames import (Decimator, PlanarOdometry, RobotFrames, odometry_transform,
                                  predicted_pose)

MOTORS = load_motors()
DESIGNS = {
    'lls_description/robot.yaml': load_design(),
    'climbing design': ClimbDesign().robot(load_design(), 0.1),
    'moved hips, longer pivot': RobotDesign().replace(hips={'fore_aft': 0.02, 'lateral': 0.05},
                                                      leg={'crank_pivot_offset': 0.03}),
}
ROOT_JOINTS = {'root_x', 'root_y', 'root_yaw'}
JOINT_NAMES = ['left_hip', 'left_crank', 'right_hip', 'right_crank']     # /joint_states (README)


def floats(text):
    return np.array([float(x) for x in text.split()])


def rpy_matrix(roll, pitch, yaw):
    """URDF's rpy: R = Rz(yaw) Ry(pitch) Rx(roll)."""
    cr, sr, cp, sp, cy, sy = (math.cos(roll), math.sin(roll), math.cos(pitch), math.sin(pitch),
                              math.cos(yaw), math.sin(yaw))
    rz = np.array([[cy, -sy, 0], [sy, cy, 0], [0, 0, 1]])
    ry = np.array([[cp, 0, sp], [0, 1, 0], [-sp, 0, cp]])
    rx = np.array([[1, 0, 0], [0, cr, -sr], [0, sr, cr]])
    return rz @ ry @ rx


def quat_matrix(q):
    """(w, x, y, z) -> rotation matrix."""
    m = np.zeros(9)
    mujoco.mju_quat2Mat(m, np.asarray(q, dtype=float))
    return m.reshape(3, 3)


def name(model, kind, i):
    return mujoco.mj_id2name(model, kind, i)


@pytest.fixture(scope='module', params=sorted(DESIGNS))
def pair(request):
    design = DESIGNS[request.param]
    model = mujoco.MjModel.from_xml_string(build_mjcf(design, MOTORS))
    urdf = ET.fromstring(build_urdf(design, MOTORS))
    return design, model, urdf


def link_name(model, body):
    """The URDF link of an MJCF body: the torso is base_link."""
    n = name(model, mujoco.mjtObj.mjOBJ_BODY, body)
    return 'base_link' if n == 'torso' else n


def test_the_urdf_has_the_mjcfs_joints_at_its_bodies_places_about_its_axes(pair):
    _, model, urdf = pair
    joints = {j.get('name'): j for j in urdf.findall('joint')}
    mj_joints = {name(model, mujoco.mjtObj.mjOBJ_JOINT, i): i for i in range(model.njnt)}
    assert set(joints) == set(mj_joints) - ROOT_JOINTS
    assert set(JOINT_NAMES) <= set(joints)
    for joint_name, j in joints.items():
        i = mj_joints[joint_name]
        body = model.jnt_bodyid[i]
        assert j.find('child').get('link') == link_name(model, body), joint_name
        assert j.find('parent').get('link') == link_name(model, model.body_parentid[body]), joint_name
        origin = j.find('origin')
        np.testing.assert_allclose(floats(origin.get('xyz')), model.body_pos[body], atol=1e-9, err_msg=joint_name)
        np.testing.assert_allclose(floats(origin.get('rpy')), 0.0, atol=0)
        np.testing.assert_allclose(model.body_quat[body], [1, 0, 0, 0], atol=1e-12)   # bodies are not turned
        np.testing.assert_allclose(floats(j.find('axis').get('xyz')), model.jnt_axis[i], atol=1e-12,
                                   err_msg=joint_name)
        kind = model.jnt_type[i]
        if kind == mujoco.mjtJoint.mjJNT_HINGE:
            assert j.get('type') == ('revolute' if model.jnt_limited[i] else 'continuous'), joint_name
        else:
            assert kind == mujoco.mjtJoint.mjJNT_SLIDE and j.get('type') == 'prismatic', joint_name
        if model.jnt_limited[i]:
            limit = j.find('limit')
            np.testing.assert_allclose([float(limit.get('lower')), float(limit.get('upper'))],
                                       model.jnt_range[i], atol=1e-12, err_msg=joint_name)


def test_the_sliders_limits_are_the_crank_slider_travel(pair):
    """MuJoCo leaves the slider unlimited (the rod loop bounds it); URDF needs limits: the slider pin's
    travel over a turn of the crank, s(alpha) = r cos(alpha) + sqrt(L^2 - r^2 sin^2(alpha)) - (r + L)."""
    design, _, urdf = pair
    r, L = design.leg.crank_length, design.leg.rod_length
    alpha = np.linspace(0.0, 2.0 * math.pi, 100001)
    travel = r * np.cos(alpha) + np.sqrt(L ** 2 - (r * np.sin(alpha)) ** 2) - (r + L)
    for side in ('left', 'right'):
        limit = next(j for j in urdf.findall('joint') if j.get('name') == f'{side}_slider').find('limit')
        assert float(limit.get('lower')) == pytest.approx(travel.min(), abs=1e-9)
        assert float(limit.get('upper')) == pytest.approx(travel.max(), abs=1e-9)


def test_the_urdfs_links_have_the_mjcfs_shapes_masses_and_inertias(pair):
    _, model, urdf = pair
    links = {link.get('name'): link for link in urdf.findall('link')}
    colors = {m.get('name'): floats(m.find('color').get('rgba')) for m in urdf.findall('material')}
    assert set(links) == {link_name(model, b) for b in range(1, model.nbody)}
    for body in range(1, model.nbody):
        link = links[link_name(model, body)]
        inertial = link.find('inertial')
        assert float(inertial.find('mass').get('value')) == pytest.approx(model.body_mass[body], rel=1e-8)
        np.testing.assert_allclose(floats(inertial.find('origin').get('xyz')), model.body_ipos[body], atol=1e-9)
        np.testing.assert_allclose(model.body_iquat[body], [1, 0, 0, 0], atol=1e-12)
        inertia = inertial.find('inertia')
        np.testing.assert_allclose([float(inertia.get(k)) for k in ('ixx', 'iyy', 'izz')], model.body_inertia[body],
                                   rtol=1e-8)
        assert [float(inertia.get(k)) for k in ('ixy', 'ixz', 'iyz')] == [0.0, 0.0, 0.0]
        visuals = link.findall('visual')
        geoms = range(model.body_geomadr[body], model.body_geomadr[body] + model.body_geomnum[body])
        assert len(visuals) == len(geoms), link.get('name')
        for visual, g in zip(visuals, geoms):
            where = f"{link.get('name')} geom {g}"
            shape = visual.find('geometry')[0]
            origin = visual.find('origin')
            np.testing.assert_allclose(floats(origin.get('xyz')), model.geom_pos[g], atol=1e-9, err_msg=where)
            np.testing.assert_allclose(colors[visual.find('material').get('name')], model.geom_rgba[g],
                                       atol=1e-6, err_msg=where)
            kind = model.geom_type[g]
            if kind == mujoco.mjtGeom.mjGEOM_CAPSULE:          # a cylinder of the capsule's length and axis
                assert shape.tag == 'cylinder', where
                assert float(shape.get('radius')) == pytest.approx(model.geom_size[g][0], rel=1e-8)
                assert float(shape.get('length')) == pytest.approx(2 * model.geom_size[g][1], rel=1e-8)
                z_urdf = rpy_matrix(*floats(origin.get('rpy')))[:, 2]
                z_mj = quat_matrix(model.geom_quat[g])[:, 2]
                assert abs(float(z_urdf @ z_mj)) == pytest.approx(1.0, abs=1e-8), where
            elif kind == mujoco.mjtGeom.mjGEOM_SPHERE:
                assert shape.tag == 'sphere' and float(shape.get('radius')) == pytest.approx(model.geom_size[g][0])
            else:
                assert kind == mujoco.mjtGeom.mjGEOM_BOX and shape.tag == 'box', where
                np.testing.assert_allclose(floats(shape.get('size')), 2 * model.geom_size[g], rtol=1e-8)


def test_mujocos_urdf_parser_reads_the_same_chain(pair):
    """A second, strict URDF reader: MuJoCo's own import of the URDF (it needs limits on every
    revolute and prismatic joint) gives the MJCF's joints, limits and body places."""
    design, model, _ = pair
    from_urdf = mujoco.MjModel.from_xml_string(build_urdf(design, MOTORS))
    for i in range(from_urdf.njnt):
        joint_name = name(from_urdf, mujoco.mjtObj.mjOBJ_JOINT, i)
        j = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, joint_name)
        np.testing.assert_allclose(from_urdf.body_pos[from_urdf.jnt_bodyid[i]], model.body_pos[model.jnt_bodyid[j]],
                                   atol=1e-9, err_msg=joint_name)
        np.testing.assert_allclose(from_urdf.jnt_axis[i], model.jnt_axis[j], atol=1e-12)
    assert from_urdf.njnt == model.njnt - len(ROOT_JOINTS)


# --------------------------------------------------------------------------- the transforms

def frames_of(design=RobotDesign()):
    return RobotFrames(robot_tree(design, MOTORS), design.leg.crank_length, design.leg.rod_length)


def quat_to_matrix(q):
    """(x, y, z, w) -> rotation matrix (written out, not MuJoCo's)."""
    x, y, z, w = q
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                     [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                     [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])


def in_base(transforms):
    """{frame: (position, rotation)} of every child frame in base_link, by chaining the transforms."""
    by_child = {t.child: t for t in transforms}
    poses = {'base_link': (np.zeros(3), np.eye(3))}

    def pose(frame):
        if frame not in poses:
            t = by_child[frame]
            p, r = pose(t.parent)
            poses[frame] = (p + r @ np.array(t.translation), r @ quat_to_matrix(t.rotation))
        return poses[frame]

    for frame in by_child:
        pose(frame)
    return poses


def yaw(r):
    return math.atan2(r[1, 0], r[0, 0])


def test_a_hip_at_90_degrees_puts_the_crank_and_the_foot_where_the_hand_puts_them():
    """The paper's robot: hips at (-0.04, +-0.06) m, crank pivot 0.02 m down the leg, crank 0.015 m,
    rod 0.05 m, rest length 0.14 m (at crank angle pi/2 the foot is at the rest length)."""
    poses = in_base(frames_of().transforms(JOINT_NAMES, [math.pi / 2, math.pi / 2, 0.0, math.pi / 2]))
    # Left: the leg points along +y. The crank pivot is 0.02 m up it, 0.012 m above the plane; the crank
    # (about +z) turned by the hip's pi/2 and its own pi/2 points along -x; the foot is 0.14 m up +y.
    p, r = poses['left_crank_link']
    np.testing.assert_allclose(p, [-0.04, 0.06 + 0.02, 0.012], atol=1e-12)
    assert yaw(r) == pytest.approx(math.pi)
    np.testing.assert_allclose(poses['left_foot'][0], [-0.04, 0.06 + 0.14, 0.0], atol=1e-12)
    # The rod runs from the crank pin (0.015 m along -x from the pivot) to the slider pin, on the leg
    # axis sqrt(0.05^2 - 0.015^2) m past the pivot.
    pin = np.array([-0.04 - 0.015, 0.08, 0.012])
    slider_pin = np.array([-0.04, 0.08 + math.sqrt(0.05 ** 2 - 0.015 ** 2), 0.012])
    p, r = poses['left_rod']
    np.testing.assert_allclose(p, pin, atol=1e-12)
    np.testing.assert_allclose(p + r @ [0.05, 0, 0], slider_pin, atol=1e-12)
    np.testing.assert_allclose(poses['left_slider'][0], slider_pin, atol=1e-12)
    # Right: the leg along +x; its crank turns about -z, so pi/2 points it along -y (outwards).
    p, r = poses['right_crank_link']
    np.testing.assert_allclose(p, [-0.04 + 0.02, -0.06, 0.012], atol=1e-12)
    assert yaw(r) == pytest.approx(-math.pi / 2)
    np.testing.assert_allclose(poses['right_rod'][0], [-0.02, -0.06 - 0.015, 0.012], atol=1e-12)
    np.testing.assert_allclose(poses['right_foot'][0], [-0.04 + 0.14, -0.06, 0.0], atol=1e-12)
    # Crank at 0 (along the leg): the slider pin at the full r + L, the foot 0.015 + (0.05 - sqrt(0.05^2 - 0.015^2))
    # beyond the rest length (eq. 1's l0 + r plus the finite rod's correction).
    poses = in_base(frames_of().transforms(JOINT_NAMES, [0.0, 0.0, 0.0, 0.0]))
    extra = 0.015 + 0.05 - math.sqrt(0.05 ** 2 - 0.015 ** 2)
    np.testing.assert_allclose(poses['left_foot'][0], [-0.04 + 0.14 + extra, 0.06, 0.0], atol=1e-12)


@pytest.mark.parametrize('design_name', sorted(DESIGNS))
def test_the_transforms_are_mujocos_forward_kinematics_and_close_the_rod_loop(design_name):
    design = DESIGNS[design_name]
    model = mujoco.MjModel.from_xml_string(build_mjcf(design, MOTORS))
    data = mujoco.MjData(model)
    frames = frames_of(design)
    rng = np.random.default_rng(3)
    for _ in range(20):
        measured = dict(zip(JOINT_NAMES, rng.uniform(-7.0, 7.0, 4)))
        values = frames.joint_values(measured)
        data.qpos[:] = 0.0
        for joint, value in values.items():
            data.qpos[model.jnt_qposadr[mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, joint)]] = value
        mujoco.mj_kinematics(model, data)
        poses = in_base(frames.transforms(list(measured), list(measured.values())))
        torso = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, 'torso')
        for frame, (p, r) in poses.items():
            body = torso if frame == 'base_link' else mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, frame)
            # (the MJCF's numbers are written to 9 digits)
            np.testing.assert_allclose(p, data.xpos[body] - data.xpos[torso], rtol=0, atol=1e-9, err_msg=frame)
            np.testing.assert_allclose(r, data.xmat[body].reshape(3, 3), rtol=0, atol=1e-9, err_msg=frame)
        for side in ('left', 'right'):       # the rod's tip is on the slider pin (the MJCF's rod_loop)
            rod, slider = (mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, f'{side}_{b}') for b in ('rod', 'slider'))
            tip = data.xpos[rod] + data.xmat[rod].reshape(3, 3) @ [design.leg.rod_length, 0, 0]
            np.testing.assert_allclose(tip, data.xpos[slider], rtol=0, atol=1e-9)


def test_a_leg_without_a_finite_hip_or_crank_is_left_out_and_a_bad_joint_state_refused():
    frames = frames_of()
    children = {t.child for t in frames.transforms(JOINT_NAMES, [0.1, float('nan'), 0.2, 0.3])}
    assert children == {'right_leg', 'right_crank_link', 'right_rod', 'right_slider', 'right_foot'}
    assert frames.transforms(['left_hip'], [0.1]) == []
    with pytest.raises(ValueError, match='a joint state has 4 names and 3 positions'):
        frames.transforms(JOINT_NAMES, [0.0, 0.0, 0.0])


def test_odom_to_base_link_is_carried_on_the_twist_within_the_horizon():
    straight = PlanarOdometry(10.0, 1.0, 2.0, math.pi / 2, vx=1.0)
    assert predicted_pose(straight, 10.1, 0.25) == pytest.approx((1.0, 2.1, math.pi / 2))
    assert predicted_pose(straight, 11.0, 0.25) == pytest.approx((1.0, 2.25, math.pi / 2))   # at most the horizon
    assert predicted_pose(straight, 9.0, 0.25) == pytest.approx((1.0, 2.0, math.pi / 2))     # older: the pose
    assert predicted_pose(straight, 10.1, 0.0) == pytest.approx((1.0, 2.0, math.pi / 2))     # 0: held
    # A quarter circle of radius 1 m: 1 m/s forward, 1 rad/s left, from the origin facing +x.
    turn = PlanarOdometry(0.0, 0.0, 0.0, 0.0, vx=1.0, yaw_rate=1.0)
    assert predicted_pose(turn, math.pi / 2, 5.0) == pytest.approx((1.0, 1.0, math.pi / 2))
    # Moving to its left at 1 m/s while turning left at 1 rad/s: the velocity in odom is (-sin t, cos t).
    left_turn = PlanarOdometry(0.0, 0.0, 0.0, 0.0, vy=1.0, yaw_rate=1.0)
    assert predicted_pose(left_turn, math.pi / 2, 5.0) == pytest.approx((-1.0, 1.0, math.pi / 2))
    sideways = PlanarOdometry(0.0, 0.0, 0.0, math.pi, vy=0.5)          # facing -x, moving to its left: -y
    assert predicted_pose(sideways, 1.0, 5.0) == pytest.approx((0.0, -0.5, math.pi), abs=1e-12)
    t = odometry_transform(turn, math.pi / 2, 5.0, 'odom', 'base_link')
    assert (t.parent, t.child) == ('odom', 'base_link')
    assert t.translation == pytest.approx((1.0, 1.0, 0.0))
    assert t.rotation == pytest.approx((0.0, 0.0, math.sin(math.pi / 4), math.cos(math.pi / 4)))
    assert odometry_transform(None, 3.0, 5.0, 'odom', 'base_link').rotation == (0.0, 0.0, 0.0, 1.0)


def test_the_decimator_passes_one_sample_a_period_and_starts_again_when_time_goes_back():
    decimator = Decimator(50.0)
    samples = [round(0.005 * i, 3) for i in range(40)]                    # 200 Hz for 0.2 s
    assert [t for t in samples if decimator.take(t)] == [0.0, 0.02, 0.04, 0.06, 0.08, 0.1, 0.12, 0.14, 0.16, 0.18]
    assert decimator.take(1.0) and not decimator.take(1.01) and decimator.take(1.02)     # after a gap
    assert decimator.take(1.055) and not decimator.take(1.065) and decimator.take(1.075)   # 20 ms apart, always
    assert decimator.take(0.0)                                            # a new run: time went back
    with pytest.raises(ValueError):
        Decimator(0.0)
