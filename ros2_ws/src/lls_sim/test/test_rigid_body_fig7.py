"""Fig. 7 of the paper: the periodic gait at beta_des = 1.04 rad with the Section IV-A parameters."""
import math

import numpy as np
import pytest

from lls_control.leg_angle_law import LegAngleGains, c3_coefficient
from lls_sim.rigid_body.params import SECTION_IV_A, ModelConventions
from lls_sim.rigid_body.periodic_gait import find_periodic_gait
from lls_sim.rigid_body.return_map import ReturnMap
from lls_sim.rigid_body.stride import simulate_stride

PAPER = dict(v=1.025, delta=0.16, theta=-0.021, theta_dot=-0.907)


@pytest.fixture(scope="module")
def rm():
    return ReturnMap()


@pytest.fixture(scope="module")
def gait(rm):
    return find_periodic_gait(rm, 1.04, PAPER["delta"])


def test_section_iv_a_values():
    p = SECTION_IV_A
    assert (p.m, p.k, p.I, p.l0, p.l_dev, p.c, abs(p.d1), p.d2) == (1.5, 315.0, 0.00894, 0.14, 0.015, 1.0, 0.06, -0.04)


def test_fig7_gait_matches_paper(gait):
    assert abs(gait.v - PAPER["v"]) <= 0.02 * PAPER["v"]
    assert abs(gait.theta - PAPER["theta"]) <= 0.01
    assert abs(gait.theta_dot - PAPER["theta_dot"]) <= 0.05
    assert gait.residual < 1e-9


def test_fig7_step_period_and_omega_are_physical(gait):
    # one stance = half a stride; Table I's robot stride frequency is 3.44 Hz (0.145 s per stance)
    assert 0.12 < gait.step_period < 0.2
    # the crank turns by about half a revolution during a stance (brake, then push)
    assert 0.8 * math.pi < gait.omega * gait.step_period < 1.4 * math.pi


def test_c3_is_fig8_value(gait):
    assert round(c3_coefficient(LegAngleGains(0.18, -0.02), gait.beta_td, gait.beta_lo), 2) == 0.84


def test_literal_phase_does_not_reproduce_fig7():
    g = find_periodic_gait(ReturnMap(conventions=ModelConventions(crank_phase_td=math.pi / 2)), 1.04, 0.16)
    assert abs(g.v - PAPER["v"]) > 0.02 * PAPER["v"]


def test_periodic_gait_is_fixed_point_of_controlled_map_for_any_gains(rm, gait):
    Z = gait.Z
    for c1, c2 in [(0.18, -0.02), (0.7, 0.15), (-0.5, 0.9)]:
        Z1 = rm.step(Z, gait.omega, (gait.beta_td, gait.beta_lo), LegAngleGains(c1, c2))
        assert np.allclose(Z1, Z, atol=1e-9)


def test_stride_is_periodic_and_braking_first(rm, gait):
    s = simulate_stride(rm, gait)
    assert s.period == pytest.approx(2 * gait.step_period, rel=1e-9)
    # the body returns to the touch-down state after a left and a right stance
    assert s.theta[-1] == pytest.approx(gait.theta, abs=1e-9)
    assert s.theta_dot[-1] == pytest.approx(gait.theta_dot, abs=1e-8)
    # fore-aft force: deceleration in the first part of stance, acceleration later
    n = len(s.t[s.t <= s.t_right_td])
    assert s.fy[n // 5] < 0 < s.fy[4 * n // 5]
    # left stance pushes the body to the right (+x), right stance to the left
    assert s.fx[n // 2] > 0 and s.fx[n + n // 2] < 0
    # mean forward speed near 1 m/s, as the paper says
    assert s.y[-1] / s.period == pytest.approx(1.0, abs=0.03)


def _spring_force_along(rm, traj, omega):
    p = rm.params
    h = rm.hip_body("left")
    th = traj.states[:, 2]
    hip_x = traj.states[:, 0] + np.cos(th) * h[0] - np.sin(th) * h[1]
    hip_y = traj.states[:, 1] + np.sin(th) * h[0] + np.cos(th) * h[1]
    L = np.hypot(hip_x - traj.foot[0], hip_y - traj.foot[1])
    l = p.l0 - p.l_dev * np.sin(omega * traj.t)
    return p.k * (l - L)


def test_liftoff_event_is_located_exactly(rm, gait):
    traj = rm.stance_trajectory(gait.v, gait.delta, gait.theta, gait.theta_dot, gait.beta_td, gait.omega)
    fs = _spring_force_along(rm, traj, gait.omega)
    assert abs(fs[0]) < 1e-12  # touch-down at the rest length
    assert abs(fs[-1]) < 1e-9  # lift-off exactly at zero spring force [N]
    assert np.all(fs[1:-1] > 0)  # and not earlier: no overshoot, no missed crossing
