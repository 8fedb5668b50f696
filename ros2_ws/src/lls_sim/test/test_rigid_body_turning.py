"""Steady turns of the rigid-body LLS (lls_sim.rigid_body.turning) against what must hold: the straight gait
at zero yaw, the mirror image, the energy balance of a level stride, the radius from the path's own chord."""
import math

import numpy as np
import pytest

from lls_sim.rigid_body.incline_gaits import stance_balance_at
from lls_sim.rigid_body.params import SECTION_IV_A
from lls_sim.rigid_body.periodic_gait import find_periodic_gait
from lls_sim.rigid_body.return_map import ReturnMap
from lls_sim.rigid_body.traverse import stride, traverse_map
from lls_sim.rigid_body.turning import find_turning_gait, turning_branch, turning_eigenvalues

BETA, SPEED = 1.04, 1.0


@pytest.fixture(scope="module")
def rm():
    return traverse_map(SECTION_IV_A)


@pytest.fixture(scope="module")
def left_turn(rm):
    return find_turning_gait(rm, BETA, SPEED, 0.1)


def test_no_yaw_change_is_the_straight_periodic_gait_to_the_digit(rm):
    turn = find_turning_gait(rm, BETA, SPEED, 0.0)
    straight = find_periodic_gait(ReturnMap(SECTION_IV_A), BETA, turn.delta)     # the mirrored step map
    assert turn.steer == pytest.approx(0.0, abs=1e-10)
    assert straight.v == pytest.approx(SPEED, abs=1e-9)
    assert (turn.theta_dot, turn.omega) == pytest.approx((straight.theta_dot, straight.omega), abs=1e-8)
    assert turn.stance_times == pytest.approx((straight.step_period,) * 2, abs=1e-10)
    assert turn.yaw_rate == 0.0 and math.isinf(turn.radius)


def test_a_left_turn_steers_with_the_right_leg_and_its_mirror_is_the_right_turn(rm, left_turn):
    assert left_turn.yaw_rate > 0.0 and left_turn.steer < 0.0        # + CCW: the right leg lands wider
    bl, br = left_turn.touchdown_angles
    mid = stride(rm, left_turn.state, bl, br, left_turn.omega).left   # its right touch-down
    # The mirror image (x -> -x in W): the right stance becomes a left one at the right leg's angle.
    right_turn = find_turning_gait(rm, BETA, mid.v, -0.1)
    assert right_turn.steer == pytest.approx(-left_turn.steer, abs=1e-9)
    assert right_turn.omega == pytest.approx(left_turn.omega, abs=1e-8)
    assert (right_turn.delta, right_turn.theta_dot) == pytest.approx((-mid.delta, -mid.theta_dot), abs=1e-9)
    assert right_turn.stance_times == pytest.approx(left_turn.stance_times[::-1], abs=1e-10)


def test_the_crank_pays_the_damper_over_a_turning_stride(rm, left_turn):
    bl, br = left_turn.touchdown_angles
    g = left_turn
    mid = stride(rm, g.state, bl, br, g.omega).left
    left = stance_balance_at(rm, g.v, g.delta, 0.0, g.theta_dot, bl, g.omega, g.stance_times[0], "left")
    right = stance_balance_at(rm, mid.v, mid.delta, mid.theta, mid.theta_dot, br, g.omega, g.stance_times[1],
                              "right")
    crank, damper = left.crank_work + right.crank_work, left.damper_loss + right.damper_loss
    assert damper > 0.0
    assert crank == pytest.approx(damper, rel=1e-6)


def test_the_touchdowns_lie_on_a_circle_of_about_speed_over_yaw_rate(rm, left_turn):
    """On a circle a chord spans 2 r sin(dtheta / 2): r from the COM's displacement over 10 strides is the
    one-stride radius; and about v / yaw rate (v at the touch-down: the speed swings within a stride)."""
    g, z = left_turn, left_turn.state.copy()
    start, path = np.zeros(2), np.zeros(2)
    for _ in range(10):
        s = stride(rm, z, *g.touchdown_angles, g.omega)
        path, z = path + s.displacement, s.state
    assert z[2] == pytest.approx(10 * g.yaw_per_stride, abs=1e-8)          # the yaw advanced, nothing else
    np.testing.assert_allclose(z[[0, 1, 3]], g.state[[0, 1, 3]], atol=1e-8)
    chord_radius = np.linalg.norm(path - start) / (2.0 * math.sin(10 * g.yaw_per_stride / 2.0))
    assert chord_radius == pytest.approx(g.radius, rel=1e-7)
    assert g.radius == pytest.approx(g.v / g.yaw_rate, rel=0.05)


def test_the_branch_ends_with_a_reason_and_its_yaw_rate_grows_with_the_steer(rm):
    branch = turning_branch(rm, BETA, SPEED, step=0.05, max_yaw=0.2)
    rates = [g.yaw_rate for g in branch.gaits]
    assert rates[0] == 0.0 and all(b > a for a, b in zip(rates, rates[1:]))
    assert branch.tightest.yaw_per_stride == pytest.approx(0.2, abs=1e-12) and "reached" in branch.end_reason
    ends = turning_branch(rm, BETA, SPEED, step=0.05, max_yaw=1.0)
    assert ends.tightest.yaw_per_stride < 1.0 and ends.end_reason.startswith("no turn beyond")
    lam, heading = turning_eigenvalues(rm, branch.gaits[2])
    assert heading == pytest.approx(1.0, abs=1e-5)                   # a turn rotated is a turn


@pytest.mark.parametrize("bad", [dict(speed=0.0), dict(yaw_per_stride=math.nan), dict(yaw_per_stride=4.0)])
def test_bad_arguments_are_refused_by_name(rm, bad):
    args = dict(beta_td=BETA, speed=SPEED, yaw_per_stride=0.1) | bad
    with pytest.raises(ValueError, match=next(iter(bad))):
        find_turning_gait(rm, **args)
