"""The climbing design on the MuJoCo robot: 10 deg for 60 strides, what each part of it does, its identification."""
import dataclasses
import math

import numpy as np
import pytest

from lls_control.climb_feedback import feedback_for, read_feedbacks
from lls_control.stance_yaw_hold import YawHoldGains
from lls_sim.mujoco_model.climb_identification import (ClimbDesign, closed_loop_eigenvalues, delayed_lqr, fit_map,
                                                       fit_observer, rigid_climbing_gait, rigid_progress_speed)
from lls_sim.mujoco_model.metrics import steady_gait, step_metrics
from lls_sim.mujoco_model.robot_params import load_design
from lls_control.controller_config import ControllerConfig
from lls_sim.mujoco_model.runner import RunConfig, run

CLIMB = ClimbDesign()
DESIGN = load_design()


def climb(deg, duration, feedback=None, seed=0):
    alpha = math.radians(deg)
    feedback = feedback if feedback is not None else feedback_for(alpha, CLIMB.crank_length, read_feedbacks())
    return run(RunConfig(duration=duration, seed=seed, record=True), CLIMB.robot(DESIGN, alpha),
               controllers=ControllerConfig(climb=feedback))


@pytest.fixture(scope="module")
def ten_degrees():
    return climb(10.0, 28.0)


def test_the_robot_climbs_10_degrees_for_60_strides_on_its_claws(ten_degrees):
    r = ten_degrees
    steps = step_metrics(r)
    assert not r.failed, r.failure
    assert len(steps) // 2 >= 60
    assert r.grip_peak < DESIGN.claws.grip_force            # the claws held every stance
    dx, dy = r.log["x"][-1] - r.log["x"][0], r.log["y"][-1] - r.log["y"][0]
    assert abs(math.degrees(math.atan2(dy, dx))) < 3.0     # up the fall line, the course held by the yaw hold
    assert dx * math.sin(math.radians(10.0)) > 4.0         # metres of height gained (~1 m/s for 28 s)


@pytest.mark.parametrize("deg", [5.0, 10.0])
def test_the_two_models_agree_within_15_percent_in_speed(deg, ten_degrees):
    r = ten_degrees if deg == 10.0 else climb(deg, 15.0)
    robot = steady_gait(r, 40).mean_speed
    rigid = rigid_progress_speed(CLIMB, CLIMB.robot(DESIGN, math.radians(deg)), math.radians(deg))
    assert abs(robot / rigid - 1.0) < 0.15


def test_without_the_yaw_hold_the_climb_is_lost():
    fb = feedback_for(math.radians(10.0), CLIMB.crank_length, read_feedbacks())
    r = climb(10.0, 10.0, dataclasses.replace(fb, yaw_hold=YawHoldGains()))
    assert r.failed


def test_without_the_stride_feedback_the_climb_is_lost():
    fb = feedback_for(math.radians(10.0), CLIMB.crank_length, read_feedbacks())
    r = climb(10.0, 20.0, fb.held())
    assert r.failed


def test_the_yaw_holds_cubic_follows_the_rigid_body_stance():
    alpha = math.radians(10.0)
    rm, g = rigid_climbing_gait(CLIMB, CLIMB.robot(DESIGN, alpha), alpha)
    fb = feedback_for(alpha, CLIMB.crank_length, read_feedbacks())
    tr = rm.stance_trajectory(g.v, g.delta, g.theta, g.theta_dot, g.beta_td, g.omega)
    cubic = np.array([fb.reference.at(t)[0] for t in tr.t])
    assert np.max(np.abs(cubic - tr.states[:, 2])) < 0.02
    assert fb.reference.stance_time == pytest.approx(tr.t[-1], rel=1e-9)


def test_the_map_fit_and_the_observer_fit_recover_a_known_linear_system():
    rng = np.random.default_rng(0)
    A = np.array([[0.5, 1.1, 0, 0], [-1.2, 0.6, 0, 0], [0, 0, -0.5, 0.1], [0, 0.3, 0, 0.2]])   # |eig| 1.2
    B = rng.normal(size=(4, 2))
    c = rng.normal(size=4)
    transitions = []
    for _ in range(40):
        x, u = rng.normal(size=4), rng.normal(size=2)
        transitions.append((x, u, c + A @ x + B @ u))
    A_fit, B_fit, rms = fit_map(transitions)
    assert A_fit == pytest.approx(A, abs=1e-10) and B_fit == pytest.approx(B, abs=1e-10) and max(rms) < 1e-10
    W = rng.normal(size=(8, 4))
    samples = [(m, m @ W) for m in rng.normal(size=(30, 8))]
    assert fit_observer(samples)[0] == pytest.approx(W, abs=1e-10)


def test_the_delayed_lqr_holds_an_unstable_map_with_its_one_stance_delay():
    A = np.array([[0.5, 1.1, 0, 0], [-1.2, 0.6, 0, 0], [0, 0, -0.5, 0.1], [0, 0.3, 0, 0.2]])
    B = np.array([[-1.0, 0.03], [-1.8, 0.01], [0.2, 0.0], [-0.15, 0.0]])
    K = delayed_lqr(A, B, np.array([0.05, 0.05, 0.05, 0.5]), np.array([0.05, 5.0]))
    assert max(abs(closed_loop_eigenvalues(A, B, K))) < 1.0
    # simulate it: u_{n+1} is chosen at stance n from x_n and u_n
    x, u = np.array([0.05, -0.05, 0.02, 0.3]), np.zeros(2)
    for _ in range(60):
        x, u = A @ x + B @ u, -K @ np.concatenate([x, u])
    assert np.max(np.abs(x)) < 1e-6
