"""The climb's stride feedback: the delayed LQR law, its observer's measurement, the run's bookkeeping, the file."""
import dataclasses
import json
import math

import numpy as np
import pytest

from lls_control.climb_feedback import (MEASUREMENTS, ClimbController, ClimbFeedback, feedback_for, measurement,
                                        read_feedbacks, write_feedbacks)
from lls_control.climb_policy import ClimbPolicy
from lls_control.contact_events import EventKind, LegEvent
from lls_control.conventions import leg_angle_to_hip_angle
from lls_control.gait_planner import GaitPlanner
from lls_control.leg_odometry import StanceOdometry
from lls_control.plan_making import stance_plan_for
from lls_control.stance_yaw_hold import StanceYawReference, YawHoldGains

X_STAR = (1.25, 0.43, -0.06, -0.79)
U_STAR = (1.04, 26.0)
RNG = np.random.default_rng(3)
K = RNG.normal(size=(2, 6)) * 0.1


def feedback(gain=K, observer=None, **changes):
    observer = np.zeros((len(MEASUREMENTS), 4)) if observer is None else observer
    fb = ClimbFeedback(math.radians(10), 0.03, X_STAR, U_STAR, tuple(map(tuple, gain)), tuple(map(tuple, observer)),
                       YawHoldGains(1.0, 0.4), StanceYawReference(-0.056, -0.95, 0.196), 0.99)
    return dataclasses.replace(fb, **changes)


def stance(side, speed=1.0, direction=0.3, turn=0.05, duration=0.2):
    """A StanceOdometry whose mean velocity in its body frame at lift-off has that speed and direction."""
    c, s = math.cos(turn), math.sin(turn)
    vx, vy = speed * math.cos(direction), speed * math.sin(direction)
    dx, dy = (c * vx - s * vy) * duration, (s * vx + c * vy) * duration     # the inverse of body_velocity's turn
    return StanceOdometry(3, side, 1.0, 1.0 + duration, dx, dy, turn, True, 0.0, 0.0, 0.0)


def test_on_the_gait_the_law_gives_the_gaits_inputs_and_off_it_minus_k_times_the_deviation():
    fb = feedback()
    assert fb.inputs(X_STAR, U_STAR) == pytest.approx(U_STAR, abs=1e-15)
    dx, du = np.array([0.01, -0.02, 0.005, 0.1]), np.array([0.003, -0.4])
    expected = np.array(U_STAR) - K[:, :4] @ dx - K[:, 4:] @ du
    assert fb.inputs(np.array(X_STAR) + dx, np.array(U_STAR) + du) == pytest.approx(expected, abs=1e-12)


def test_the_inputs_are_clipped_to_their_ranges():
    fb = feedback(gain=np.array([[-100.0, 0, 0, 0, 0, 0], [100.0, 0, 0, 0, 0, 0]]))
    assert fb.inputs(np.array(X_STAR) + [1.0, 0, 0, 0], U_STAR) == (fb.beta_range[1], fb.omega_range[0])


def test_the_measurement_is_the_last_stance_in_its_own_mirrored_frame():
    left = measurement(stance("left", 1.1, 0.35, 0.04, 0.19), 0.2, "right", 0.1, (1.05, 25.0))
    assert left == pytest.approx([1.1, 0.35, 0.04, 0.19, -(0.2 - 0.1), 1.05, 25.0, 1.0], abs=1e-12)
    right = measurement(stance("right", 1.1, -0.35, -0.04, 0.19), -0.2, "left", 0.1, (1.05, 25.0))
    assert right == pytest.approx([1.1, 0.35, 0.04, 0.19, -0.2 - 0.1, 1.05, 25.0, 1.0], abs=1e-12)


def test_the_controller_feeds_each_stance_its_own_inputs_through_the_one_stance_delay():
    # An observer that reads the measured stance's beta input as v: x = (beta_prev, 0, 0, 0); the gain
    # turns v into the next omega. So omega_{n+1} - omega* = -k (beta_{n-1} - v*).
    observer = np.zeros((len(MEASUREMENTS), 4))
    observer[MEASUREMENTS.index("beta_prev"), 0] = 1.0
    gain = np.zeros((2, 6))
    gain[0, 4] = -1.0                 # beta_{n+1} = beta* + (beta_n - beta*): a step stays
    gain[1, 0] = 1.0
    fb = feedback(gain=gain, observer=observer, x_star=(1.0, 0.0, 0.0, 0.0))
    run = ClimbController(fb, start_side="left")
    assert run.course == 0.0                              # the gyro's zero at a start on x*'s theta = 0
    # stance 1 (right) begins: no odometry yet -> u*
    assert run.on_touchdown("right", 0.0) == pytest.approx(U_STAR)
    run.on_stance(stance("right"))
    # stance 2 (left): the odometry of stance 1 ran u* -> v_hat = beta* = 1.04
    beta, omega = run.on_touchdown("left", 0.0)
    assert omega == pytest.approx(U_STAR[1] - (U_STAR[0] - 1.0)) and beta == pytest.approx(U_STAR[0])
    assert run.estimates == 1


def test_without_a_gyro_or_a_stance_the_controller_holds_the_gait():
    run = ClimbController(feedback(), start_side=None)
    run.on_stance(stance("left"))
    assert run.on_touchdown("right", None) == pytest.approx(U_STAR) and run.course is None
    assert run.estimates == 0


def test_the_planner_plans_the_feedbacks_inputs_and_the_yaw_hold():
    fb = feedback()
    planner = GaitPlanner(fb.gait(), climb=fb)
    assert planner.gait.speed == X_STAR[0] and planner.gait.omega == U_STAR[1] and isinstance(planner.policy, ClimbPolicy)
    lo = LegEvent(EventKind.LIFTOFF, "left", 0.19, leg_angle_to_hip_angle(0.99, "left", "lo"), 0, 2.0, 0.0)
    td = LegEvent(EventKind.TOUCHDOWN, "right", 0.19, leg_angle_to_hip_angle(1.04, "right", "td"), 1, 2.0, 0.0)
    assert planner.on_event(lo) is None
    target = planner.on_event(td)
    assert (target.side, target.step_index) == ("left", 2)
    assert (target.beta, target.omega) == pytest.approx(U_STAR)           # no odometry of stance 1 yet
    assert target.hip_angle == pytest.approx(leg_angle_to_hip_angle(U_STAR[0], "left", "td"))
    plan = stance_plan_for(target)
    assert (plan.yaw_kp, plan.yaw_kd) == (1.0, 0.4)
    assert (plan.yaw_td, plan.yaw_rate_td, plan.stance_time) == (-0.056, -0.95, 0.196)
    assert plan.course == pytest.approx(-X_STAR[2])         # started in a left stance on theta*: course = -theta*


def test_the_file_round_trips_and_a_bad_one_is_named(tmp_path):
    path = tmp_path / "fb.json"
    fb = feedback(notes={"a": 1})
    write_feedbacks(path, [fb])
    assert read_feedbacks(path) == [fb]
    assert feedback_for(math.radians(10.01), 0.03, [fb]) == fb
    with pytest.raises(ValueError, match=r"no climb feedback for 5 deg .*identified: 10 deg / 30 mm"):
        feedback_for(math.radians(5), 0.03, [fb])
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps([{"incline": 0.1}]))
    with pytest.raises(ValueError, match=r"bad.json\[0\]: not a climb feedback entry"):
        read_feedbacks(bad)
    bad.write_text("{")
    with pytest.raises(ValueError, match="bad.json: not JSON"):
        read_feedbacks(bad)
    with pytest.raises(ValueError, match="gain must be finite numbers of shape"):
        feedback(gain=np.zeros((2, 5)))


def test_the_packaged_feedbacks_hold_their_own_identified_maps():
    # The closed loop of the identified map (A, B in the notes) with the delay, built here from the shipped K.
    feedbacks = read_feedbacks()
    assert {round(math.degrees(f.incline), 6) for f in feedbacks} >= {5.0, 10.0}
    for fb in feedbacks:
        A, B, K_ = np.array(fb.notes["A"]), np.array(fb.notes["B"]), np.array(fb.gain)
        closed = np.block([[A, B], [-K_[:, :4], -K_[:, 4:]]])
        assert max(abs(np.linalg.eigvals(A))) > 1.0               # the gait alone is unstable
        assert max(abs(np.linalg.eigvals(closed))) < 0.7          # the feedback holds it
