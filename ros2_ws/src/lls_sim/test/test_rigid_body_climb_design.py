"""The 10 deg climb's design in the rigid-body model: a 30 mm crank and a stride-level state feedback."""
import json
import math
import subprocess
import sys

import numpy as np
import pytest
from scipy.linalg import solve_discrete_are

from lls_sim.rigid_body.incline_gaits import stance_balance
from lls_sim.rigid_body.stability import stance_jacobian
from lls_sim.rigid_body.stride_feedback import (FeedbackWeights, best_leg_angle_law, climbing_gait,
                                                design_stride_feedback, run_strides)

TEN_DEG = math.radians(10.0)


@pytest.fixture(scope="module")
def climb():
    rm, gait = climbing_gait(TEN_DEG, 0.03, 1.04, 0.4)
    return rm, gait, design_stride_feedback(rm, gait)


def test_the_climbing_gait_repeats_and_its_crank_pays_for_the_height(climb):
    """Periodic (the mirrored lift-off is the touch-down), and the crank's work is the damper's loss plus
    m g times the height gained, the height from the COM's displacement over the stance."""
    rm, gait, _ = climb
    lo, (dx, dy) = rm.lift_off_displaced(gait.v, gait.delta, gait.theta, gait.theta_dot, gait.beta_td, gait.omega)
    assert lo.mirrored == pytest.approx([gait.v, gait.delta, gait.theta, gait.theta_dot], abs=1e-9)
    b = stance_balance(rm, gait)
    height = rm.incline.uphill_rate((dx, dy))
    assert height > 0.0
    assert b.gravity_work == pytest.approx(rm.params.m * rm.incline.g * height, rel=1e-8)
    assert b.crank_work == pytest.approx(b.gravity_work + b.damper_loss, abs=1e-9)
    # the 15 mm crank of the paper has no gait this steep (docs/slopes.md, finding 1)
    with pytest.raises(ValueError, match=r"no periodic gait at an incline of \+10.00 deg .* \(l_dev = 0.015 m\) ends at 6"):
        climbing_gait(TEN_DEG, 0.015, 1.04, 0.4)


def test_the_linearisation_predicts_the_nonlinear_stance(climb):
    rm, gait, fb = climb
    dx, du = np.array([1e-4, -1e-4, 5e-5, 1e-3]), np.array([2e-4, 0.01])
    x, u = fb.x_star + dx, fb.u_star + du
    lo = rm.lift_off(*x, *u)
    predicted = fb.x_star + fb.A @ dx + fb.B @ du
    assert np.max(np.abs(lo.mirrored - predicted) / np.abs(lo.mirrored - fb.x_star).max()) < 0.02


def test_the_feedback_solves_the_riccati_equation_and_holds_what_eq2_cannot(climb):
    rm, gait, fb = climb
    w = FeedbackWeights()
    Q, R = np.diag(1 / np.square(w.state_scale)), np.diag(1 / np.square(w.input_scale))
    P = solve_discrete_are(fb.A, fb.B, Q, R)
    # the optimal gain: (R + B'PB) K = B'PA
    assert (R + fb.B.T @ P @ fb.B) @ fb.K == pytest.approx(fb.B.T @ P @ fb.A, rel=1e-9, abs=1e-9)
    assert np.max(np.abs(fb.open_loop_eigenvalues())) > 1.5
    assert np.max(np.abs(fb.closed_loop_eigenvalues())) < 0.5
    best = best_leg_angle_law(stance_jacobian(rm, gait), c_range=1.0, slope_range=100.0)
    assert best[0] > 1.0


def test_the_feedback_climbs_60_strides_where_held_inputs_fall(climb):
    rm, gait, fb = climb
    kick = fb.x_star + np.array([0.02, 0.02, 0.0, 0.0])
    fed, held = run_strides(rm, fb, kick, 120), run_strides(rm, fb.held(), kick, 120)
    assert fed.failure == "" and fed.strides == 60
    assert np.abs(fed.states[-1] - fb.x_star).max() < 1e-6
    assert held.failure and held.stances < 20


def test_the_feedback_holds_a_model_that_is_not_the_one_it_was_designed_on(climb):
    """Designed on c = 1 kg/s, run on 1.3 kg/s: it climbs on, at the other model's own speed."""
    from dataclasses import replace

    from lls_sim.rigid_body.return_map import ReturnMap

    rm, gait, fb = climb
    other = ReturnMap(replace(rm.params, c=1.3 * rm.params.c), rm.conventions, incline=rm.incline)
    run = run_strides(other, fb, fb.x_star, 120)
    assert run.failure == "" and run.strides == 60
    assert np.abs(run.states[-1] - run.states[-3]).max() < 1e-6       # settled to a gait (period 2 stances)
    assert run.states[-1][0] < gait.v                               # more damping, slower


@pytest.mark.parametrize("weights", [dict(state_scale=(0.05, 0.05, 0.05)), dict(input_scale=(0.05, 0.0)),
                                     dict(state_scale=(0.05, math.nan, 0.05, 0.5))])
def test_bad_weights_are_refused(weights):
    with pytest.raises(ValueError, match="FeedbackWeights"):
        FeedbackWeights(**weights)


def test_climb_design_command_prints_the_design_and_writes_its_figure(tmp_path):
    proc = subprocess.run([sys.executable, "-m", "lls_sim.rigid_body", "climb-design", "--json", "--out", str(tmp_path)],
                          capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr
    data = json.loads(proc.stdout)
    assert data["feedback_strides"] == 60 and data["feedback_failure"] == ""
    assert data["held_failure"] and data["leg_angle_law_best"]["max_eig"] > 1.0
    assert data["balance"]["residual"] == pytest.approx(0.0, abs=1e-9)
    assert (tmp_path / "climb_design.png").stat().st_size > 10_000
    bad = subprocess.run([sys.executable, "-m", "lls_sim.rigid_body", "climb-design", "--incline", "95"],
                         capture_output=True, text=True, timeout=120)
    assert bad.returncode == 2 and "[-90, 90]" in bad.stderr


def test_incline_command_takes_the_crank_length():
    """The fold moves with the crank's stroke: at delta = 0.5 the paper's 15 mm crank folds before 6.5 deg,
    a 25 mm one climbs past 10 deg, with the crank paying for the height at each incline."""
    def rows(crank):
        proc = subprocess.run([sys.executable, "-m", "lls_sim.rigid_body", "incline", "--json", "--crank-length", crank,
                               "--delta", "0.5", "--min-deg", "0", "--max-deg", "10.5", "--step-deg", "0.5"],
                              capture_output=True, text=True, timeout=300)
        assert proc.returncode == 0, proc.stderr
        return json.loads(proc.stdout)["rows"]

    short, long_ = rows("0.015"), rows("0.025")
    assert 5.0 <= max(r["alpha_deg"] for r in short) < 6.5
    assert max(r["alpha_deg"] for r in long_) == pytest.approx(10.5)
    for r in long_:
        b = r["balance"]
        assert b["crank_work"] == pytest.approx(b["gravity_work"] + b["damper_loss"] + b["mechanical_change"], abs=1e-9)
