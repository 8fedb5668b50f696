"""Planned braking (lls_control.brake_plan) and the gait planner's use of it."""
import math

import numpy as np
import pytest

from lls_control.brake_plan import (COLUMNS, STANCES, BrakeParams, BrakePlan, BrakePlanTable, PlannedBrake,
                                    write_brake_csv)
from lls_control.contact_events import EventKind, LegEvent
from lls_control.conventions import leg_angle_to_hip_angle
from lls_control.gait_planner import GaitPlanner
from lls_control.gait_table import GaitTable
from lls_control.leg_angle_law import LegAngleGains, next_touchdown_angle
from lls_control.speed_regulator import SpeedLoopParams


def _linear_plan(start, drop):
    """A plan whose every number is a different linear function of (start, drop)."""
    k = np.arange(4 * STANCES)
    values = 1.0 + 0.1 * k + (0.3 + 0.01 * k) * start - (0.2 + 0.02 * k) * drop
    return BrakePlan.from_row([start, start - drop, *values])


def _linear_table():
    return BrakePlanTable([_linear_plan(s, d) for s in (0.8, 0.9, 1.0, 1.1) for d in (0.05, 0.1, 0.15)])


@pytest.mark.parametrize("start, drop", [(0.8, 0.05), (0.93, 0.07), (1.04, 0.149), (1.1, 0.15), (0.85, 0.1)])
def test_the_lookup_is_exact_between_the_grid_points_for_plans_linear_in_start_and_drop(start, drop):
    got = _linear_table().lookup(start, start - drop)
    assert got.row() == pytest.approx(_linear_plan(start, drop).row(), abs=1e-12)


@pytest.mark.parametrize("start, to", [(0.79, 0.7), (1.11, 1.0), (1.0, 0.96), (1.0, 0.84), (math.nan, 0.8),
                                       (1.0, math.inf)])
def test_outside_the_grid_there_is_no_plan(start, to):
    assert _linear_table().lookup(start, to) is None


def test_a_table_that_is_not_a_full_grid_is_refused():
    plans = [_linear_plan(s, d) for s in (0.8, 0.9) for d in (0.05, 0.1)]
    with pytest.raises(ValueError, match="full grid"):
        BrakePlanTable(plans[:-1])


def test_the_csv_reads_back_what_was_written_and_a_wrong_header_names_the_file(tmp_path):
    plans = [_linear_plan(s, d) for s in (0.8, 0.9) for d in (0.05, 0.1)]
    path = tmp_path / "plans.csv"
    write_brake_csv(path, plans)
    table = BrakePlanTable.from_csv(path)
    for p in plans:
        assert table.lookup(p.from_speed, p.to_speed).row() == pytest.approx(p.row(), rel=1e-5)
    bad = tmp_path / "bad.csv"
    bad.write_text(",".join(COLUMNS[:-1]) + "\n")
    with pytest.raises(ValueError, match="bad.csv: header"):
        BrakePlanTable.from_csv(bad)


def test_the_shipped_plans_cover_the_brakes_of_the_speed_range():
    """From every gait the robot runs at 0.75-1.4 m/s (table speeds through the feed-forward), down by the
    0.2 m/s that a -0.3 m/s step's brake takes; crank rates forward, angles within the hip's reach."""
    table, loop = BrakePlanTable.default(), SpeedLoopParams()
    lo, hi = table.start_range
    assert lo <= 0.75 * loop.feedforward_ratio(0.75) and 1.4 * loop.feedforward_ratio(1.4) <= hi
    assert table.drop_range == pytest.approx((0.025, 0.2))
    for start in np.linspace(lo, hi, 9):
        plan = table.lookup(start, start - 0.2)
        assert all(0.0 < w < 60.0 for w in plan.omega)
        assert all(0.6 <= b <= 1.45 for b in plan.beta_td)


def test_a_plan_that_holds_one_gait_is_eq_2_with_eq_4s_c3():
    td, lo = 1.05, 1.0
    held = BrakePlan(1.0, 0.9, (td,) * STANCES, (lo,) * STANCES, (20.0,) * STANCES, (0.15,) * STANCES)
    brake = PlannedBrake(held, td, lo, td, lo)
    gains = LegAngleGains(0.6, 0.3)
    assert brake.touchdown_angle(td, lo, gains.c1, gains.c2) == pytest.approx(td)   # on the gait: no offset
    for beta_td, beta_lo in ((1.1, 0.97), (1.0, 1.04), (1.07, 1.02)):
        expected = next_touchdown_angle(beta_td, beta_lo, td, lo, gains)
        assert brake.touchdown_angle(beta_td, beta_lo, gains.c1, gains.c2) == pytest.approx(expected)


def test_the_brake_runs_the_plans_three_cranks_then_one_stance_of_the_end_gait_and_tracks_the_plans_angles():
    plan = BrakePlan(1.0, 0.8, (0.95, 1.0, 1.1), (1.2, 1.25, 1.15), (18.0, 12.0, 16.0), (0.15, 0.16, 0.2))
    brake = PlannedBrake(plan, 1.05, 1.0, 1.12, 1.08)
    cranks, angles = [], []
    while brake.in_plan:
        cranks.append(brake.crank())
        angles.append(brake.touchdown_angle(1.05, 1.0, 0.0, 0.0))   # c1 = c2 = 0: the plan's own angles
    assert cranks == [(18.0, 0.15), (12.0, 0.16), (16.0, 0.2)]
    assert angles == pytest.approx([0.95, 1.0, 1.1])
    assert not brake.done
    assert brake.touchdown_angle(1.1, 1.15, 0.0, 0.0) == pytest.approx(1.12)          # the end gait's
    assert brake.done


@pytest.mark.parametrize("field, value", [("fraction", 0.0), ("fraction", 1.0), ("fraction", math.nan),
                                          ("min_step", 0.0), ("min_step", -0.1)])
def test_bad_brake_parameters_are_refused_with_their_name(field, value):
    with pytest.raises(ValueError, match=f"BrakeParams.{field}"):
        BrakeParams(**{field: value})


def _event(kind, side, step, t, beta, crank=0.0):
    phase = "td" if kind == EventKind.TOUCHDOWN else "lo"
    return LegEvent(kind, side, t, leg_angle_to_hip_angle(beta, side, phase), step, crank, 0.0)


class _Robot:
    """Contact events of a robot on the planner's gait (every stance the gait's angles and period)."""

    def __init__(self, planner):
        self.planner, self.t, self.step = planner, 0.0, 0
        g = planner.gait
        planner.on_event(_event(EventKind.LIFTOFF, "right", 0, 0.0, g.beta_des_lo))

    def stance(self):
        """One stance: its touch-down (the plan it produced) and its lift-off."""
        g, p = self.planner.gait, self.planner
        self.step += 1
        side = "left" if self.step % 2 else "right"
        plan = p.on_event(_event(EventKind.TOUCHDOWN, side, self.step, self.t, g.beta_des_td))
        self.t += g.step_period
        p.on_event(_event(EventKind.LIFTOFF, side, self.step, self.t, g.beta_des_lo, crank=g.omega * g.step_period))
        return plan


def _running(start):
    planner = GaitPlanner.at_speed(GaitTable.default(), start, speed_loop=SpeedLoopParams(),
                                   brake_plans=BrakePlanTable.default())
    robot = _Robot(planner)
    for _ in range(4):
        robot.stance()
    return planner, robot


def test_a_step_down_plans_the_brakes_three_stances_then_the_end_gait_then_the_transition():
    planner, robot = _running(1.0)
    v, start = planner.regulator.stride_speed(), planner.gait
    planner.command_speed(0.7)
    aim = planner.regulator.table_speed_for(0.7 + 0.35 * (v - 0.7))
    end = planner.policy.table.lookup(max(aim, start.speed - 0.2))         # at most the table's largest drop
    assert aim < start.speed - 0.2                                   # (a -0.3 m/s step from 1.0 m/s takes it)
    expected = BrakePlanTable.default().lookup(start.speed, end.speed)
    plans = [robot.stance() for _ in range(STANCES + 1)]
    assert [p.omega for p in plans[:STANCES]] == pytest.approx(list(expected.omega))
    assert plans[STANCES].omega == pytest.approx(end.omega)
    assert planner.policy.brakes == 1 and planner.policy.brake is None
    assert planner.policy.transition.started == 0
    robot.stance()                                     # the transition decides at the next touch-down
    assert planner.policy.transition.started == 1


@pytest.mark.parametrize("command", [0.9, 1.2])
def test_a_small_step_down_or_a_step_up_starts_no_brake(command):
    planner, robot = _running(1.0)
    planner.command_speed(command)
    robot.stance()
    assert planner.policy.brakes == 0 and planner.policy.brake is None
    assert planner.policy.transition.started == 1
