"""Small-count versions of benchmarks/fuzz_protocol_v2.py (which runs >= 10^5 cases per property).

The board is the C firmware's (lls_board.board.BoardFirmware), each plan sent to it as a frame."""
import sys
from pathlib import Path

from hypothesis import HealthCheck, given, settings

from lls_board.board import BoardFirmware
from lls_board.leg_servo import stance_plan_of, swing_plan_of
from lls_control.leg_plans import plan_problem
from lls_board import protocol as p
from lls_board.framing import FrameDecoder, frame_body

sys.path.insert(0, str(Path(__file__).resolve().parent))   # board_strategies.py, next to this file
from board_strategies import valid_plans, wire_plans  # noqa: E402

FUZZ = settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow])


def offer(body):
    """A fresh board's PLAN_ACK of the plan frame of ``body`` (header and payload), and the board."""
    fw = BoardFirmware()
    fw.tx_take()                                     # its BOARD_INFO
    fw.receive_bytes(frame_body(body), 0.0)
    (ack,) = [pk.message for pk in FrameDecoder().feed(fw.tx_take())]
    return ack, fw


def held(fw, kind, side):
    c = fw.held_plan(kind, side)
    return None if c is None else (stance_plan_of(c) if kind == 'stance' else swing_plan_of(c))


@FUZZ
@given(valid_plans)
def test_every_valid_plan_is_loaded_by_the_board(plan):
    ack, fw = offer(p.pack_body(p.plan_message(plan), 1))
    assert ack.result == p.PlanResult.LOADED
    kind = 'stance' if isinstance(plan, p.StancePlan) else 'swing'
    assert held(fw, kind, plan.side) == plan


@FUZZ
@given(wire_plans)
def test_every_plan_off_the_wire_is_judged_as_plan_problem_says_and_a_refused_one_changes_nothing(plan):
    body = p.pack_body(p.plan_message(plan), 1)
    decoded = p.parse_body(body).packet.message.plan
    ack, fw = offer(body)
    reason = plan_problem(decoded)
    assert ack.result == p.PlanResult.of(reason)
    kind = 'stance' if isinstance(decoded, p.StancePlan) else 'swing'
    assert (fw.held_plan(kind, decoded.side) is None) == (reason is not None)
