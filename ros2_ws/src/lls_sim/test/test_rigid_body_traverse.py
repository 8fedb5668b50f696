"""The rigid-body LLS across the fall line (the traverse): level ground and the fall line reproduced by the
stride map, symmetry, energy and momentum balances, eigenvalues against an independent computation."""
import json
import math
import subprocess
import sys

import numpy as np
import pytest

from lls_sim.rigid_body.incline import STANDARD_GRAVITY, Incline
from lls_sim.rigid_body.params import SECTION_IV_A
from lls_sim.rigid_body.periodic_gait import find_periodic_gait
from lls_sim.rigid_body.return_map import ReturnMap
from lls_sim.rigid_body.traverse import (analyse_traverse, find_traverse_gait, level_guess, stride,
                                         traverse_branch, traverse_map)

ACROSS = math.pi / 2          # uphill on the runner's right
DEGREES = (2.0, 5.0, 10.0)


@pytest.fixture(scope="module")
def level():
    return find_periodic_gait(ReturnMap(), 1.04, 0.16)


@pytest.fixture(scope="module")
def branch(level):
    rows = traverse_branch(np.radians(np.arange(0.0, 10.01, 0.5)), ACROSS, 1.04, level.v, level_guess(level))
    return {round(math.degrees(rm.incline.alpha), 6): analyse_traverse(rm, g) for rm, g in filter(None, rows)}


def test_on_level_ground_the_stride_map_finds_the_mirrored_gait(level):
    g = find_traverse_gait(traverse_map(incline=Incline(0.0, ACROSS)), 1.04, level.v, guess=level_guess(level))
    assert g.steer == pytest.approx(0.0, abs=1e-12)
    np.testing.assert_allclose(g.state, level.state, atol=1e-10)
    assert g.omega == pytest.approx(level.omega, abs=1e-8)
    assert g.stance_times == pytest.approx((level.step_period, level.step_period), abs=1e-12)
    assert g.beta_lo == pytest.approx((level.beta_lo, level.beta_lo), abs=1e-10)


def test_up_the_fall_line_the_stride_map_finds_the_mirrored_incline_gait():
    alpha = math.radians(2.0)
    mirrored = find_periodic_gait(ReturnMap(incline=Incline.uphill(alpha)), 1.04, 0.16)
    g = find_traverse_gait(traverse_map(incline=Incline.uphill(alpha)), 1.04, mirrored.v,
                           guess=level_guess(mirrored))
    assert g.steer == pytest.approx(0.0, abs=1e-10)
    np.testing.assert_allclose(g.state, mirrored.state, atol=1e-9)
    assert g.omega == pytest.approx(mirrored.omega, abs=1e-7)


def test_a_traverse_the_other_way_is_the_mirror_image(branch, level):
    """Uphill on the left (heading -pi/2): the same stride with the legs' roles swapped. The stride starts at
    a left touch-down, which is the mirror of the right touch-down of the uphill-on-the-right stride (its
    speed is that touch-down's)."""
    alpha = math.radians(5.0)
    right = branch[5.0].gait
    bl, br = right.touchdown_angles
    half = stride(traverse_map(incline=Incline(alpha, ACROSS)), right.state, bl, br, right.omega).left
    # start Newton a little off the expected answer
    g = find_traverse_gait(traverse_map(incline=Incline(alpha, -ACROSS)), 1.04, half.v,
                           guess=(-half.delta + 0.01, -half.theta, -half.theta_dot, right.omega + 0.1, -right.steer))
    assert g.steer == pytest.approx(-right.steer, abs=1e-9)
    assert g.omega == pytest.approx(right.omega, abs=1e-8)
    np.testing.assert_allclose(g.state, [half.v, -half.delta, -half.theta, -half.theta_dot], atol=1e-9)
    assert g.stance_times == pytest.approx(right.stance_times[::-1], abs=1e-10)


@pytest.mark.parametrize("deg", DEGREES)
def test_along_the_contour_the_crank_pays_the_damper_alone(branch, deg):
    """Across the fall line a periodic stride gains no height: crank work = damper loss (scipy DOP853), and
    each stance closes its own balance against the mechanical energy change."""
    r = branch[deg]
    assert abs(r.gravity_work) < 1e-9
    assert abs(r.balance_residual) < 1e-9 * max(1.0, r.crank_work)
    assert r.crank_work > 0.0
    for stance in (r.left, r.right):
        assert abs(stance.residual) < 1e-9


@pytest.mark.parametrize("deg", DEGREES)
def test_the_legs_lateral_impulses_carry_the_downhill_pull(branch, deg):
    """Momentum over a periodic stride: J_x(left) + J_x(right) + m g_x T_stride = 0, and g_y = 0 here."""
    r = branch[deg]
    gx, gy = r.incline.plane_gravity()
    m, period = SECTION_IV_A.m, r.gait.stride_period
    assert gy == pytest.approx(0.0, abs=1e-12)
    assert gx == pytest.approx(-STANDARD_GRAVITY * math.sin(math.radians(deg)))
    assert r.left.lateral_impulse + r.right.lateral_impulse + m * gx * period == pytest.approx(0.0, abs=1e-9)
    assert r.left.fore_aft_impulse + r.right.fore_aft_impulse == pytest.approx(0.0, abs=1e-9)


def test_the_downhill_leg_lands_wider_and_the_uphill_leg_unloads(branch):
    """Physics of the traverse: the legs steer against the pull (left, downhill, lands at the larger angle)
    and the uphill leg's push and stance shrink as the incline grows, but it never pulls (spring leg)."""
    degs = sorted(branch)
    steers = [branch[d].gait.steer for d in degs]
    uphill = [branch[d].uphill_leg for d in degs]
    assert branch[degs[1]].uphill_side == "right"
    assert all(s > 0.0 for s in steers[1:])
    assert all(b[0] < a[0] for a, b in zip(uphill, uphill[1:]))      # the uphill push falls
    assert all(b[1] < a[1] for a, b in zip(uphill, uphill[1:]))      # and its stance shortens
    assert all(push > 0.0 for push, _, _ in uphill)


def test_stride_eigenvalues_on_level_ground_are_the_squared_step_map_ones(level):
    """Independent computation: the mirrored step map's Jacobian J (held angle), by central differences
    here. On level ground a stride is exactly two mirrored steps, so its Jacobian is J^2 and its eigenvalues
    are those of J^2, one of them the rotation's +1."""
    rm = ReturnMap()
    z0, h = level.state, 1e-6
    J = np.empty((4, 4))
    for j in range(4):
        zp, zm = z0.copy(), z0.copy()
        zp[j] += h
        zm[j] -= h
        J[:, j] = (rm.lift_off(*zp, level.beta_td, level.omega).mirrored
                   - rm.lift_off(*zm, level.beta_td, level.omega).mirrored) / (2 * h)
    expected = np.sort_complex(np.linalg.eigvals(np.linalg.matrix_power(J, 2)))
    tm = traverse_map(incline=Incline(0.0, ACROSS))
    g = find_traverse_gait(tm, 1.04, level.v, guess=level_guess(level))
    r = analyse_traverse(tm, g)
    np.testing.assert_allclose(np.sort_complex(r.eigenvalues), expected, atol=1e-5)
    assert r.heading_eigenvalue == pytest.approx(1.0, abs=1e-5)


def test_the_mirrored_map_refuses_a_traverse_and_the_stride_map_refuses_the_step_map():
    with pytest.raises(ValueError, match="fall line"):
        ReturnMap(incline=Incline(0.1, ACROSS))
    tm = traverse_map(incline=Incline(0.1, ACROSS))
    with pytest.raises(ValueError, match="mirrored=False"):
        tm.step(np.array([1.0, 0.16, 0.0, -0.9, 1.04]), 23.0)
    with pytest.raises(ValueError, match="mirrored=False"):
        find_periodic_gait(tm, 1.04, 0.16)


def test_bad_input_is_refused_with_the_name():
    with pytest.raises(ValueError, match="heading"):
        traverse_branch([0.0, 0.1], heading=math.nan)
    with pytest.raises(ValueError, match="alphas"):
        traverse_branch([0.0, 2.0])
    with pytest.raises(ValueError, match="speed"):
        find_traverse_gait(traverse_map(incline=Incline(0.1, ACROSS)), 1.04, -1.0)


def test_the_cli_prints_the_traverse_and_where_it_ends(tmp_path):
    out = subprocess.run([sys.executable, "-m", "lls_sim.rigid_body", "traverse", "--max-deg", "3",
                          "--step-deg", "1", "--out", str(tmp_path)], capture_output=True, text=True, timeout=300)
    assert out.returncode == 0, out.stderr
    assert "strides found from 0 to 3.00 deg; grid ends" in out.stdout
    assert (tmp_path / "traverse_gaits.png").stat().st_size > 10_000
    for args, message in ((["--max-deg", "95"], "--max-deg must be in (0, 90] deg"),
                          (["--heading", "0"], "runs along the fall line: use lls_analysis incline")):
        bad = subprocess.run([sys.executable, "-m", "lls_sim.rigid_body", "traverse", *args],
                             capture_output=True, text=True, timeout=300)
        assert bad.returncode == 2 and message in bad.stderr


def test_the_steer_command_gives_the_heading_holds_settings():
    """``lls_analysis steer``: the traverse's steer for the table gait of a commanded speed, and the integral
    gain, that run_stack.sh --heading passes to the planner; nothing up the fall line."""
    def steer(*args):
        out = subprocess.run([sys.executable, "-m", "lls_sim.rigid_body", "steer", "--json", *args],
                             capture_output=True, text=True, timeout=300)
        assert out.returncode == 0, out.stderr
        return json.loads(out.stdout)
    across = steer("--incline", "1", "--heading", "90", "--speed", "1.0")
    assert 0.02 < across["feedforward"] < 0.05 and across["integral_gain"] > 0.0
    other_way = steer("--incline", "1", "--heading", "-90", "--speed", "1.0")
    assert other_way["feedforward"] == pytest.approx(-across["feedforward"], rel=0.05)
    assert across["across"] is True
    assert steer("--incline", "1", "--heading", "0") == {"across": False, "feedforward": 0.0, "integral_gain": 0.0,
                                                         "table_speed": across["table_speed"]}
