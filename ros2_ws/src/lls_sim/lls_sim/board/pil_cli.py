"""``board_pil``: the board's firmware binary under QEMU, on a pty, driving the MuJoCo robot (processor in the loop).

    board_pil --link /tmp/lls_board [--time-scale 1.0] [--truth-log truth.csv] [--duration 30]
              [--channel eth|uart1-socket|uart1-pty] [--elf FILE.elf] [--stats-json stats.json]

Then: ``scripts/run_stack.sh --backend serial --port /tmp/lls_board``.
Ctrl-C (SIGINT) or SIGTERM stop it (QEMU is stopped by its PID, the symlink removed).
The firmware is ros2_ws/build_firmware/mps2_an500/lls_mps2_an500_pil.elf (scripts/build_firmware.sh).
"""
from __future__ import annotations

import argparse
import signal
import sys

from lls_sim.realtime_priority import EMULATOR_PRIORITY, chrt_prefix, set_priority

from .pil import CHANNELS, BoardGone, PilConfig, PilHarness


def parse_args(argv=None) -> argparse.Namespace:
    ap = argparse.ArgumentParser(prog='board_pil', description=__doc__.split('\n\n')[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument('--link', help='create this symlink to the board\'s host pty (UART0)')
    ap.add_argument('--speed', type=float, default=1.0, help='start on the gait table\'s gait at this speed [m/s]')
    ap.add_argument('--seed', type=int, default=0)
    ap.add_argument('--truth-log', help='write the ground truth (t, x, y, yaw, vx, vy, armed) to this CSV')
    ap.add_argument('--stats-json', help='write the per-period costs (round trip, physics) to this JSON at the end')
    ap.add_argument('--duration', type=float, help='stop after this many seconds of board time (held or not)')
    ap.add_argument('--time-scale', type=float, default=1.0,
                    help='board seconds per wall second (1: real time; 0.5: twice slower)')
    ap.add_argument('--channel', choices=CHANNELS, default='eth',
                    help='the plant link: the board\'s Ethernet (default; one packet per frame) or its UART1')
    ap.add_argument('--elf', help='the PIL firmware (default: $LLS_PIL_ELF or the build tree\'s)')
    ap.add_argument('--no-hold', action='store_true', help='run the physics before the first ARM too')
    ap.add_argument('--no-physics', action='store_true',
                    help='no MuJoCo step, sensors frozen at the start pose (the link\'s cost alone)')
    ap.add_argument('--priority', type=int, default=EMULATOR_PRIORITY,
                    help='SCHED_FIFO priority of the harness and of QEMU (they stand for the robot and the '
                         'board\'s own processor; 0: normal scheduling)')
    return ap.parse_args(argv)


def main(argv=None) -> int:
    args = parse_args(argv)
    try:
        config = PilConfig(speed=args.speed, seed=args.seed, link=args.link, elf=args.elf, channel=args.channel,
                           truth_log=args.truth_log, stats_json=args.stats_json, duration=args.duration,
                           hold_until_armed=not args.no_hold, time_scale=args.time_scale,
                           physics=not args.no_physics,
                           qemu_prefix=tuple(chrt_prefix(args.priority)) if args.priority > 0 else ())
    except ValueError as err:
        print(f'board_pil: {err}', file=sys.stderr)
        return 2
    print(f'board_pil: harness {set_priority(args.priority)}; QEMU '
          f'{"SCHED_FIFO " + str(args.priority) if config.qemu_prefix else "normal scheduling"}', flush=True)
    try:
        harness = PilHarness(config, log=lambda text: print(text, flush=True))
    except FileNotFoundError as err:
        print(f'board_pil: {err}', file=sys.stderr)
        return 1
    for sig in (signal.SIGINT, signal.SIGTERM):
        signal.signal(sig, lambda *_: harness.stop())
    try:
        harness.run()
    except (BoardGone, FileNotFoundError) as err:
        print(f'board_pil: {err}', file=sys.stderr)
        return 1
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
