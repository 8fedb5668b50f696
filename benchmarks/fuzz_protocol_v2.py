"""Fuzz the protocol v2 decoder and the board's plan validator with Hypothesis (a script, not CI).

    python benchmarks/fuzz_protocol_v2.py [--cases 100000]

Properties (the same as the small-count unit tests in test_board_fuzz_v2.py):
* decoder: on random bytes it never raises and decodes nothing; a frame with bit flips is never
  accepted (the next good frame still decodes); every valid frame embedded in garbage decodes;
* board (the C firmware's, lls_board.board.BoardFirmware, each plan sent to it as a frame): every
  valid plan is accepted (LOADED) by a fresh board; every plan off the wire that plan_problem calls
  invalid is refused with that reason, and the leg keeps its last plan.
Prints the case count of each property.
"""
import argparse
import sys
import time
from pathlib import Path

from hypothesis import HealthCheck, given, settings, strategies as st

REPO = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(REPO / 'ros2_ws' / 'src' / 'lls_board' / 'test'))
from board_strategies import messages, valid_plans, wire_plans  # noqa: E402

from lls_board.board import BoardFirmware  # noqa: E402
from lls_control.leg_plans import plan_problem  # noqa: E402
from lls_board import framing, protocol as p  # noqa: E402

COUNTS = {}


def count(name):
    COUNTS[name] = COUNTS.get(name, 0) + 1


def random_bytes(data):
    count('random_bytes')
    decoder = framing.FrameDecoder()
    assert decoder.feed(data) == [] and decoder.stats.frames == 0


def bit_flips(msg, seq, bits):
    count('bit_flips')
    frame = bytearray(framing.encode_frame(msg, seq))
    for bit in {b % (8 * len(frame)) for b in bits}:
        frame[bit // 8] ^= 1 << (bit % 8)
    good = framing.encode_frame(p.Heartbeat(7), 99)
    packets = framing.FrameDecoder().feed(bytes(frame) + good)
    assert [(k.seq, k.message) for k in packets] == [(99, p.Heartbeat(7))]


def in_garbage(items, trailer):
    count('frames_in_garbage')
    stream = b''.join(g + framing.encode_frame(m, s) for g, m, s in items) + trailer
    packets = framing.FrameDecoder().feed(stream)
    assert [(k.seq, k.message) for k in packets] == [(s, m) for _, m, s in items]


def offer(body):
    """A fresh board's PLAN_ACK of the plan frame of ``body`` (header and payload), and the board."""
    fw = BoardFirmware()
    fw.tx_take()                                     # its BOARD_INFO
    fw.receive_bytes(framing.frame_body(body), 0.0)
    (ack,) = [pk.message for pk in framing.FrameDecoder().feed(fw.tx_take())]
    return ack, fw


def valid_plan_accepted(plan):
    count('valid_plans')
    ack, _ = offer(p.pack_body(p.plan_message(plan), 1))
    assert ack.result == p.PlanResult.LOADED, (plan, ack)


def wire_plan_judged(plan):
    count('wire_plans')
    body = p.pack_body(p.plan_message(plan), 1)
    decoded = p.parse_body(body).packet.message.plan
    ack, fw = offer(body)
    reason = plan_problem(decoded)
    assert ack.result == p.PlanResult.of(reason), (decoded, ack)
    kind = 'stance' if isinstance(decoded, p.StancePlan) else 'swing'
    assert (fw.held_plan(kind, decoded.side) is None) == (reason is not None)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    ap.add_argument('--cases', type=int, default=100_000, help='cases per property')
    ap.add_argument('--smoke', action='store_true', help='a short run: the script runs and prints its figures (the suite runs it; the figures mean nothing)')
    args = ap.parse_args()
    if args.smoke:
        args.cases = 20
    run = settings(max_examples=args.cases, deadline=None, database=None,
                   suppress_health_check=list(HealthCheck))
    props = [given(st.binary(max_size=600))(random_bytes),
             given(messages, st.integers(0, 0xFFFF), st.lists(st.integers(0, 10**6), min_size=1, max_size=8))(bit_flips),
             given(st.lists(st.tuples(st.binary(max_size=60), messages, st.integers(0, 0xFFFF)), min_size=1,
                            max_size=4), st.binary(max_size=60))(in_garbage),
             given(valid_plans)(valid_plan_accepted),
             given(wire_plans)(wire_plan_judged)]
    start = time.monotonic()
    for prop in props:
        t0 = time.monotonic()
        run(prop)()
        print(f'{prop.__name__}: {COUNTS.get(prop.__name__.replace("valid_plan_accepted", "valid_plans").replace("wire_plan_judged", "wire_plans").replace("in_garbage", "frames_in_garbage"), 0)} cases, '
              f'{time.monotonic() - t0:.0f} s, no failure', flush=True)
    print(f'FUZZ v2 total {sum(COUNTS.values())} cases in {time.monotonic() - start:.0f} s: '
          + ', '.join(f'{k}={v}' for k, v in sorted(COUNTS.items())))
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
