"""Small-count versions of benchmarks/fuzz_protocol_v2.py (which runs >= 10^5 cases per property)."""
import sys
from pathlib import Path

from hypothesis import HealthCheck, given, settings

from lls_control.leg_plans import plan_problem
from lls_sim.board import protocol as p
from lls_sim.board.board_firmware import BoardFirmware

sys.path.insert(0, str(Path(__file__).resolve().parent))   # board_strategies.py, next to this file
from board_strategies import valid_plans, wire_plans  # noqa: E402

FUZZ = settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow])


@FUZZ
@given(valid_plans)
def test_every_valid_plan_is_loaded_by_the_board(plan):
    fw = BoardFirmware()
    (ack,) = fw.receive(p.Packet(1, p.plan_message(plan)), 0.0)
    assert ack.result == p.PlanResult.LOADED
    kind = 'stance' if isinstance(plan, p.StancePlan) else 'swing'
    assert fw.held_plan(kind, plan.side) == plan


@FUZZ
@given(wire_plans)
def test_every_plan_off_the_wire_is_judged_as_plan_problem_says_and_a_refused_one_changes_nothing(plan):
    fw = BoardFirmware()
    decoded = p.parse_body(p.pack_body(p.plan_message(plan), 1)).packet.message.plan
    (ack,) = fw.receive(p.Packet(1, p.plan_message(decoded)), 0.0)
    reason = plan_problem(decoded)
    assert ack.result == p.PlanResult.of(reason)
    kind = 'stance' if isinstance(decoded, p.StancePlan) else 'swing'
    assert (fw.held_plan(kind, decoded.side) is None) == (reason is not None)
