"""The board's leg servo (the C firmware's, through lls_board.leg_servo): stance and swing on its own
switches, plans by step, never waiting for the host."""
import math
import sys
from pathlib import Path

import pytest

from lls_control.contact_events import EventKind
from lls_control.impedance import ImpedanceBatch
from lls_control.leg_plans import PlanReject, StancePlan, SwingPlan
from lls_control.leg_servo import JOINT_NAMES

sys.path.insert(0, str(Path(__file__).resolve().parent))   # servo_rig.py, next to this file
from servo_rig import DT, OMEGA, TD_CRANK, Rig, step0_plans  # noqa: E402


def run(rig, until, contacts, loads=()):
    """Samples up to (not including) time ``until``; ``loads``: {sample: plans} loaded after that sample's
    sense. Returns the events and the last sample's commands."""
    events, commands, loads = [], None, dict(loads)
    while rig.k < int(round(until / DT)):
        k, t = rig.k, rig.t
        events += rig.sample(contacts=contacts)
        for plan in loads.pop(k, ()):
            rig.servo.load(plan, t)
        commands = rig.servo.command(t)
    return events, commands


def test_a_touchdown_switches_the_leg_to_stance_and_the_crank_runs_eq1_at_the_planned_omega():
    rig = Rig()
    run(rig, 0.05, (True, False))
    # The right foot lands (debounce: 2 samples): stance 1, the right leg's, with a new plan for it.
    assert rig.servo.load(StancePlan('right', 1, 30.0), 0.05) is None
    events, _ = run(rig, 0.06, (True, True))
    assert [(e.kind, e.side, e.step_index) for e in events] == [(EventKind.TOUCHDOWN, 'right', 1)]
    t_td = events[0].time
    assert t_td == pytest.approx(0.05)                       # stamped with the first sample of the new state
    hip, crank = rig.servo.command(t_td + 0.03)[2:4]
    assert (hip.kp, hip.kd, hip.effort) == (0.0, 0.0, 0.0)    # the stance hip is a free pin joint
    alpha0 = rig.servo.command(t_td)[3].position
    assert crank.position - alpha0 == pytest.approx(30.0 * 0.03, abs=1e-12)   # eq. (1): constant omega
    assert crank.velocity == 30.0
    assert rig.servo.stance_plans_late == 0 and rig.servo.in_stance('right')


def test_a_liftoff_recirculates_the_hip_to_the_planned_angle():
    rig = Rig()
    assert rig.servo.load(SwingPlan('left', 2, 0.9), 0.0) is None
    events, _ = run(rig, 0.01, (False, True))
    assert [(e.kind, e.side) for e in events] == [(EventKind.LIFTOFF, 'left'), (EventKind.TOUCHDOWN, 'right')]
    _, commands = run(rig, 0.3, (False, True))
    hip = commands[0]
    assert hip.position == pytest.approx(0.9, abs=1e-12) and hip.velocity == 0.0   # reached, held
    assert (hip.kp, hip.kd) == (1.6, 0.03)


def test_a_plan_that_misses_its_touchdown_is_replaced_by_the_last_one_and_counted():
    rig = Rig()
    run(rig, 0.01, (False, True))            # stance 1 (right): the step-0 plans serve it
    assert rig.servo.stance_plans_late == 0 and rig.servo.swing_plans_late == 0
    events, _ = run(rig, 0.2, (True, False))  # stance 2 (left): nothing came for it
    (touchdown,) = [e for e in events if e.kind == EventKind.TOUCHDOWN]
    assert rig.servo.step_index == 2 == touchdown.step_index
    assert rig.servo.stance_plans_late == 1 and rig.servo.swing_plans_late == 1
    assert rig.servo.health()['stance_plans_late'] == 1
    assert rig.servo.stance_plan['left'].omega == OMEGA       # it runs on the last plan
    assert rig.servo.command(touchdown.time + 0.05)[1].velocity == OMEGA


def test_a_bad_plan_is_refused_by_name_and_the_leg_keeps_its_last_plan():
    rig = Rig()
    held = rig.servo.swing_plan['right'], rig.servo.stance_plan['right']
    assert rig.servo.load(SwingPlan('right', 1, math.nan), 0.0) == PlanReject.NOT_FINITE
    assert rig.servo.load(StancePlan('right', 1, 1e4), 0.0) == PlanReject.OMEGA_RANGE
    assert (rig.servo.swing_plan['right'], rig.servo.stance_plan['right']) == held
    assert rig.servo.command(0.5)[2].position == pytest.approx(-1.04, abs=1e-12)   # still recirculating there
    run(rig, 0.01, (False, True))            # now at stance 1, the right leg's, on its step-0 plan
    assert rig.servo.command(0.05)[3].velocity == OMEGA
    assert rig.servo.load(SwingPlan('left', 0, 1.0), 0.01) == PlanReject.STEP_PAST
    health = rig.servo.health()
    assert health['plans_rejected'] == 3 and health['plans_loaded'] == 0
    assert (health['rejected_not_finite'], health['rejected_omega_range'], health['rejected_step_past']) == (1, 1, 1)
    assert rig.servo.plans_rejected == {PlanReject.NOT_FINITE: 1, PlanReject.OMEGA_RANGE: 1,
                                        PlanReject.STEP_PAST: 1}


def test_a_swing_plan_arriving_mid_swing_retargets_without_a_jump():
    rig = Rig()
    rig.q = (2.1, TD_CRANK, -1.04, TD_CRANK)
    run(rig, 0.04, (False, True))            # the left leg lifted off at 0 s from 2.1 rad: swinging to 1.04
    t = 0.04
    before = rig.servo.command(t)[0].position
    assert 1.04 + 0.01 < before < 2.1 - 0.01
    assert rig.servo.load(SwingPlan('left', 2, 0.8), t) is None
    assert rig.servo.command(t)[0].position == pytest.approx(before, abs=1e-12)
    _, commands = run(rig, 0.3, (False, True))
    assert commands[0].position == pytest.approx(0.8, abs=1e-12)


def test_a_resent_plan_is_a_no_op_and_one_overtaken_by_a_newer_plan_is_step_past():
    rig = Rig()
    run(rig, 0.03, (False, True))            # the left leg recirculating
    newer = SwingPlan('left', 2, 0.8)
    assert rig.servo.load(newer, 0.03) is None
    ref_t = 0.05
    expected = rig.servo.command(ref_t)[0].position          # the recirculation as loaded at 0.03 s
    assert rig.servo.load(SwingPlan('left', 2, 0.8), 0.045) is None      # the same plan re-sent later
    assert rig.servo.offer(SwingPlan('left', 2, 0.8), 0.045) == 1        # the firmware's REPEATED
    assert rig.servo.command(ref_t)[0].position == expected              # not restarted from 0.045 s
    assert rig.servo.health()['plans_repeated'] == 2 and rig.servo.health()['plans_loaded'] == 1
    # A re-send of an older plan arriving after the newer one: refused, the newer one stays.
    assert rig.servo.load(SwingPlan('left', 1, 0.9), 0.046) == PlanReject.STEP_PAST
    assert rig.servo.swing_plan['left'] == newer
    assert rig.servo.load(StancePlan('left', 2, 25.0), 0.046) is None
    assert rig.servo.load(StancePlan('left', 1, OMEGA), 0.046) == PlanReject.STEP_PAST
    assert rig.servo.stance_plan['left'].omega == 25.0
    assert rig.servo.health()['rejected_step_past'] == 2


def test_a_plan_for_the_other_leg_or_no_leg_is_refused():
    rig = Rig()
    assert rig.servo.load(StancePlan('middle', 1, OMEGA), 0.0) == PlanReject.BAD_SIDE
    assert rig.servo.load(SwingPlan('left', 1, -1.0), 0.0) == PlanReject.ANGLE_RANGE   # a left foot on the right
    assert rig.servo.health()['plans_rejected'] == 2


def test_initial_plans_that_are_invalid_or_for_the_wrong_leg_are_refused():
    plans = step0_plans()
    with pytest.raises(ValueError, match='not_finite'):
        Rig(plans=dict(plans, left=(StancePlan('left', 0, math.nan), plans['left'][1])))
    with pytest.raises(ValueError, match='bad_side'):
        Rig(plans=dict(plans, left=(plans['right'][0], plans['left'][1])))


def test_the_references_are_the_setpoints_positions_and_nan_for_a_free_hip():
    rig = Rig()
    run(rig, 0.02, (True, False))
    commands = rig.servo.command(0.05)
    references = rig.servo.references(0.05)
    assert math.isnan(references[0])                           # the left hip in stance: free
    assert references[1:] == tuple(c.position for c in commands[1:])


def test_the_fast_path_writes_the_same_setpoints_as_the_commands():
    rig = Rig()
    batch = ImpedanceBatch(JOINT_NAMES)
    for contacts in [(True, False)] * 30 + [(False, True)] * 80:
        t = rig.t
        rig.sample(contacts=contacts)
        rig.servo.command_into(t, batch)
        for command in rig.servo.command(t):
            assert batch.get(command.name) == command


def test_the_fast_path_refuses_a_batch_of_other_joints():
    rig = Rig()
    with pytest.raises(ValueError, match='left_hip'):
        rig.servo.command_into(0.0, ImpedanceBatch(('left_hip', 'right_hip')))


def test_one_period_is_sense_then_command():
    rig, twin = Rig(), Rig()
    for k in range(60):
        t, contacts = k * DT, {'left': k < 20, 'right': k >= 10}
        out = rig.servo.period(t, rig.q, contacts)
        assert out.events == twin.servo.sense(t, twin.q, contacts)
        assert out.commands == twin.servo.command(t)
