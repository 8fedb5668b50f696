"""Speed steps planned through the rigid-body return map: how fast the model of eqs. (1)-(4) itself can
change speed (docs/speed_range.md, "How fast the model steps")."""
import json
import subprocess
import sys

import numpy as np
import pytest

from lls_control.gait_table import GaitTable
from lls_sim.rigid_body.return_map import ReturnMap
from lls_sim.rigid_body.speed_step_plan import fewest_stances, held_speeds, plan_speed_step


@pytest.fixture(scope="module")
def model():
    return ReturnMap(), GaitTable.default()


def _table_state(gait):
    return np.array([gait.speed, gait.delta, gait.theta, gait.theta_dot])


def test_a_step_down_reaches_the_slower_gait_and_stays_on_it(model):
    """Stance by stance through the compiled stance, the plan's inputs end on the table's periodic gait at
    the new speed (found by the gait search, not by the planner), well inside the issue's 10 strides, and
    that gait's own inputs then hold the speed: it is a fixed point."""
    rm, table = model
    plan = fewest_stances(rm, table, 1.2, 0.9, max_stances=8)
    assert plan.reached and 1 < plan.stances <= 8
    x = _table_state(table.lookup(1.2))
    for beta, omega in zip(plan.beta_td, plan.omega):
        x = rm.lift_off(*x, beta, omega).mirrored
    miss = np.abs(x - _table_state(table.lookup(0.9)))
    assert (miss <= [2e-3, 5e-3, 5e-3, 5e-2]).all(), miss
    np.testing.assert_allclose(held_speeds(rm, plan, 20), 0.9, rtol=1e-3)


def test_one_stance_cannot_take_a_step_of_0_3_m_s(model):
    """A stance that starts on one gait and ends on another 0.3 m/s slower, heading and yaw included, is
    more than the two inputs of one stance can do: the solver's best misses the target."""
    rm, table = model
    assert not plan_speed_step(rm, table, 1.2, 0.9, 1).reached


def test_a_step_to_the_same_speed_keeps_the_gaits_inputs(model):
    rm, table = model
    gait = table.lookup(0.8)
    plan = plan_speed_step(rm, table, 0.8, 0.8, 3)
    assert plan.reached
    np.testing.assert_allclose(plan.beta_td, gait.beta_des_td, atol=1e-4)
    np.testing.assert_allclose(plan.omega, gait.omega, atol=1e-2)


@pytest.mark.parametrize("v_from, v_to, stances, message", [
    (1.2, 0.9, 0, "stances must be an integer >= 1"),
    (1.2, 3.0, 4, r"v_to = 3.0 m/s is outside the gait table's \[0.4\d\d, 1.7\d\d\] m/s"),
    (float("nan"), 0.9, 4, "v_from = nan m/s is outside"),
])
def test_bad_steps_are_refused_with_the_name_and_range(model, v_from, v_to, stances, message):
    rm, table = model
    with pytest.raises(ValueError, match=message):
        plan_speed_step(rm, table, v_from, v_to, stances)


def test_speed_step_command_prints_the_plans_and_writes_their_figure(tmp_path):
    proc = subprocess.run([sys.executable, "-m", "lls_sim.rigid_body", "speed-step", "--json", "--steps",
                           "1.2", "0.9", "0.6", "0.9", "--out", str(tmp_path)], capture_output=True, text=True,
                          timeout=300)
    assert proc.returncode == 0, proc.stderr
    plans = json.loads(proc.stdout)["plans"]
    assert [(p["from"], p["to"], p["reached"]) for p in plans] == [(1.2, 0.9, True), (0.6, 0.9, True)]
    for p in plans:
        assert p["held_speed_range"] == pytest.approx([p["to"], p["to"]], rel=2e-3)
        assert len(p["states"]) == p["stances"] + 1 == len(p["beta_td"]) + 1
    assert (tmp_path / "speed_step_plans.png").stat().st_size > 10_000
    odd = subprocess.run([sys.executable, "-m", "lls_sim.rigid_body", "speed-step", "--steps", "0.9"],
                         capture_output=True, text=True, timeout=120)
    assert odd.returncode == 2 and "pairs of speeds" in odd.stderr


@pytest.mark.parametrize("start, drop", [(0.968, 0.19), (1.082, 0.2), (1.19, 0.137), (1.305, 0.2), (1.47, 0.088)])
def test_the_shipped_brake_plans_between_their_grid_points_still_reach_their_target_gaits(model, start, drop):
    """lls_control's brake plans, interpolated off their grid, rolled through the rigid-body stance here: the
    third touch-down lands on the table's gait at the end speed (to 0.004 m/s, 0.03 rad, 0.3 rad/s)."""
    from lls_control.brake_plan import BrakePlanTable

    rm, table = model
    plan = BrakePlanTable.default().lookup(start, start - drop)
    x = _table_state(table.lookup(start))
    for beta, omega in zip(plan.beta_td, plan.omega):
        lo = rm.lift_off(*x, beta, omega)
        x = lo.mirrored
    assert lo.beta_lo == pytest.approx(plan.beta_lo[-1], abs=0.01)
    miss = np.abs(x - _table_state(table.lookup(start - drop)))
    assert (miss <= [4e-3, 0.03, 0.03, 0.3]).all(), miss


def test_brake_table_command_writes_a_grid_the_planner_reads(tmp_path):
    from lls_control.brake_plan import BrakePlanTable

    path = tmp_path / "plans.csv"
    proc = subprocess.run([sys.executable, "-m", "lls_sim.rigid_body", "brake-table", "--csv", str(path),
                           "--min-start", "1.0", "--max-start", "1.05", "--max-drop", "0.1"],
                          capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr
    assert "wrote 12 brake plans (3 start speeds 1-1.05 m/s x 4 drops 0.025-0.1 m/s)" in proc.stdout
    table = BrakePlanTable.from_csv(path)
    assert table.start_range == pytest.approx((1.0, 1.05)) and table.drop_range == pytest.approx((0.025, 0.1))
