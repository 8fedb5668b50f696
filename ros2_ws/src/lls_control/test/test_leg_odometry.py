"""Leg odometry against body motions built forward: a foot pinned, the body moved and turned about it."""
import dataclasses
import math

import numpy as np
import pytest

from lls_control.contact_events import EventKind, LegEvent
from lls_control.leg_odometry import (LegOdometry, hip_to_foot, leg_rest_length,
                                      nominal_yaw_change, rigid_body_turn, turn_model)
from lls_description.leg_geometry import LegGeometry

GEOMETRY = LegGeometry.of_robot()


def rot(a):
    return np.array([[math.cos(a), -math.sin(a)], [math.sin(a), math.cos(a)]])


def foot_in_body(side, q, alpha):
    """The unloaded foot from the body origin, built from the hip and the leg (not with hip_to_foot)."""
    hip = np.array([GEOMETRY.hip_fore_aft, GEOMETRY.hip_lateral * (1 if side == "left" else -1)])
    return hip + leg_rest_length(GEOMETRY, alpha) * np.array([math.cos(q), math.sin(q)])


def stance(side, step, t0, t1, pose0, q0, a0, q1, a1, yaw1, gyro=True):
    """The events of a stance whose foot stays put while the body goes from pose0 to a pose with yaw1.

    Returns (touch-down, lift-off, body position at lift-off)."""
    p0, yaw0 = np.asarray(pose0[:2], float), pose0[2]
    foot = p0 + rot(yaw0) @ foot_in_body(side, q0, a0)
    p1 = foot - rot(yaw1) @ foot_in_body(side, q1, a1)
    td = LegEvent(EventKind.TOUCHDOWN, side, t0, q0, step, a0, yaw0 if gyro else None)
    lo = LegEvent(EventKind.LIFTOFF, side, t1, q1, step, a1, yaw1 if gyro else None)
    return td, lo, p1


def test_rest_length_is_eq1_at_mid_stroke_and_the_finite_rod_at_the_ends():
    r, rod, l0 = GEOMETRY.crank_length, GEOMETRY.rod_length, GEOMETRY.rest_length
    assert leg_rest_length(GEOMETRY, math.pi / 2) == pytest.approx(l0, abs=1e-15)
    # Crank along the leg: the slider at r + rod from the pivot, against sqrt(rod^2 - r^2) at mid-stroke.
    assert leg_rest_length(GEOMETRY, 0.0) == pytest.approx(l0 + r + rod - math.sqrt(rod ** 2 - r ** 2))
    assert leg_rest_length(GEOMETRY, math.pi) == pytest.approx(l0 - r + rod - math.sqrt(rod ** 2 - r ** 2))


def test_one_stance_with_the_gyro_gives_the_body_displacement():
    odo = LegOdometry(GEOMETRY)
    td, lo, p1 = stance("left", 1, 0.0, 0.16, (0.0, 0.0, 0.0), 1.05, math.pi / 2, math.pi - 1.0, 4.9, 0.05)
    assert odo.on_event(td) is None
    est = odo.on_event(lo)
    assert (est.x, est.y) == pytest.approx(tuple(p1), abs=1e-12)
    assert est.yaw == pytest.approx(0.05) and est.gyro
    assert est.speed == pytest.approx(np.hypot(*p1) / 0.16)
    # The body velocity at lift-off: the world displacement rotated into the body frame there.
    assert est.body_velocity == pytest.approx(tuple(rot(-0.05) @ p1 / 0.16), abs=1e-12)


def test_a_run_of_stances_is_dead_reckoned_in_the_odom_frame():
    """Alternating legs, a turning body, a gyro whose zero is not the odom frame's: the pose follows."""
    odo = LegOdometry(GEOMETRY)
    rng = np.random.default_rng(3)
    pose, t, gyro_zero = (0.0, 0.0, 0.0), 0.0, 0.7
    for step in range(1, 13):
        side = "left" if step % 2 else "right"
        s = 1 if side == "left" else -1
        q0, q1 = s * rng.uniform(0.9, 1.2), s * (math.pi - rng.uniform(0.9, 1.2))
        yaw1 = pose[2] + s * rng.uniform(0.02, 0.08)
        td, lo, p1 = stance(side, step, t, t + 0.16, pose, q0, rng.uniform(1.4, 1.7), q1, rng.uniform(4, 5), yaw1)
        td = LegEvent(td.kind, td.side, td.time, td.hip_angle, td.step_index, td.crank_angle, td.yaw + gyro_zero)
        lo = LegEvent(lo.kind, lo.side, lo.time, lo.hip_angle, lo.step_index, lo.crank_angle, lo.yaw + gyro_zero)
        odo.on_event(td)
        est = odo.on_event(lo)
        assert (est.x, est.y, est.yaw) == pytest.approx((p1[0], p1[1], yaw1), abs=1e-12)
        pose, t = (p1[0], p1[1], yaw1), t + 0.16
    assert odo.stances == 12 and odo.missed == 0


def test_without_the_gyro_the_modelled_turn_is_assumed():
    turn = 0.04
    td, lo, p1 = stance("left", 1, 0.0, 0.2, (0.0, 0.0, 0.0), 1.1, 1.6, math.pi - 1.05, 4.7, turn, gyro=False)
    asked = []

    def turn_of(beta):
        asked.append(beta)
        return turn

    exact = LegOdometry(GEOMETRY, turn_of)
    exact.on_event(td)
    est = exact.on_event(lo)
    assert (est.x, est.y) == pytest.approx(tuple(p1), abs=1e-12) and not est.gyro
    assert asked == [pytest.approx(1.1)]     # looked up at the stance's measured beta^TD
    # A right stance turns the other way.
    td_r, lo_r, p_r = stance("right", 1, 0.0, 0.2, (0.0, 0.0, 0.0), -1.1, 1.6, -(math.pi - 1.05), 4.7, -turn,
                             gyro=False)
    right = LegOdometry(GEOMETRY, turn_of)
    right.on_event(td_r)
    assert (right.on_event(lo_r).x, right.last.y) == pytest.approx(tuple(p_r), abs=1e-12)
    # The same stance taken as not turning (no model): off by R(turn) applied to the lift-off leg.
    wrong = LegOdometry(GEOMETRY)
    wrong.on_event(td)
    est = wrong.on_event(lo)
    assert math.hypot(est.x - p1[0], est.y - p1[1]) > 0.003


def test_turn_models_interpolate_and_the_rigid_bodys_is_minus_twice_theta():
    model = turn_model(((1.0, 0.04), (1.2, 0.06)))
    assert model(1.1) == pytest.approx(0.05) and model(0.5) == 0.04 and model(2.0) == 0.06
    with pytest.raises(ValueError, match="increasing beta"):
        turn_model(((1.2, 0.04), (1.0, 0.06)))

    class Table:
        @staticmethod
        def theta_at_beta(beta):
            return -0.02 * beta

    assert rigid_body_turn(Table)(1.0) == pytest.approx(0.04)
    assert nominal_yaw_change("left", -0.02) == pytest.approx(0.04)
    assert nominal_yaw_change("right", -0.02) == pytest.approx(-0.04)


def test_a_missed_switch_gives_no_estimate_and_says_which():
    odo = LegOdometry(GEOMETRY)
    td1, lo1, _ = stance("left", 1, 0.0, 0.16, (0, 0, 0), 1.0, 1.6, 2.1, 4.7, 0.0)
    td2, lo2, _ = stance("right", 2, 0.16, 0.32, (0, 0, 0), -1.0, 1.6, -2.1, 4.7, 0.0)
    td3, lo3, _ = stance("left", 3, 0.32, 0.48, (0, 0, 0), 1.0, 1.6, 2.1, 4.7, 0.0)
    odo.on_event(td1)
    odo.on_event(td2)                       # the left lift-off never came
    assert odo.missed == 1 and "missed lift-off of the left leg (stance 1)" in odo.last_problem
    assert odo.on_event(lo1) is None        # and once past, it pairs with nothing
    assert odo.missed == 2
    assert odo.on_event(lo2) is not None    # the right stance itself was whole
    assert odo.on_event(lo3) is None and "without its touch-down" in odo.last_problem
    assert odo.stances == 1 and odo.missed == 3


def test_the_stance_under_way_at_start_is_no_missed_switch():
    """The host starts during stance 0: its lift-off comes first, with no touch-down before it."""
    odo = LegOdometry(GEOMETRY)
    _, lo0, _ = stance("left", 0, 0.0, 0.1, (0, 0, 0), 1.0, 1.6, 2.1, 4.7, 0.0)
    td1, lo1, _ = stance("right", 1, 0.1, 0.26, (0, 0, 0), -1.0, 1.6, -2.1, 4.7, 0.0)
    assert odo.on_event(lo0) is None and odo.on_event(td1) is None
    assert odo.on_event(lo1) is not None
    assert odo.missed == 0 and odo.stances == 1


def test_events_without_crank_angles_are_refused():
    with pytest.raises(ValueError, match="crank angle"):
        LegOdometry().on_event(LegEvent(EventKind.TOUCHDOWN, "left", 0.0, 1.0, 1))


def test_hip_to_foot_is_the_left_and_right_mirror():
    xl, yl = hip_to_foot(GEOMETRY, "left", 1.0, 1.3)
    xr, yr = hip_to_foot(GEOMETRY, "right", -1.0, 1.3)
    assert (xl, yl) == pytest.approx((xr, -yr))


@pytest.mark.parametrize("bad", [dict(crank_length=0.06), dict(rest_length=float("nan")), dict(crank_length=0.0)])
def test_bad_geometry_is_refused_by_name(bad):
    with pytest.raises(ValueError, match="LegGeometry"):
        dataclasses.replace(GEOMETRY, **bad)


def test_the_robots_odometry_turns_by_the_measured_table_at_its_points():
    """LegOdometry.of_robot (the planner's and the leg_odometry node's): the turn of
    lls_control/data/stance_turn.csv, read here as plain text, at each tabulated touch-down angle."""
    from pathlib import Path

    import lls_control
    text = (Path(lls_control.__file__).parent / 'data' / 'stance_turn.csv').read_text().splitlines()
    rows = [line.split(',') for line in text if line and not line.startswith('#')][1:]
    odometry = LegOdometry.of_robot()
    assert len(rows) >= 5
    for beta, turn in rows:
        assert odometry.nominal_turn(float(beta)) == pytest.approx(float(turn), abs=1e-12)
