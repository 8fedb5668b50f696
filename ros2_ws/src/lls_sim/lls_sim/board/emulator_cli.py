"""``board_emulator``: the motor board (its C firmware) on a pty, backed by the MuJoCo robot.

    board_emulator --link /tmp/lls_board [--speed 1.0] [--truth-log truth.csv]
                   [--corrupt 0.01] [--corrupt-rx 0.005] [--drop 0.001] [--latency 0.002]
                   [--disconnect-at 5 --disconnect-for 1] [--reset-at 8]
                   [--protocol-version 2] [--garbage] [--duration 30]

Then: ``scripts/run_stack.sh --backend serial --port /tmp/lls_board``.
Ctrl-C (SIGINT) or SIGTERM stop it (the symlink is removed).
"""
from __future__ import annotations

import argparse
import signal
import sys

from lls_sim.realtime_priority import EMULATOR_PRIORITY, set_priority

from .emulator import BoardEmulator, EmulatorConfig, FaultSpec
from lls_board.protocol import PROTOCOL_VERSION

def parse_args(argv=None) -> argparse.Namespace:
    ap = argparse.ArgumentParser(prog='board_emulator', description=__doc__.split('\n\n')[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument('--link', help='create this symlink to the pty slave (needed for --disconnect-at)')
    ap.add_argument('--speed', type=float, default=1.0, help='start on the gait table\'s gait at this speed [m/s]')
    ap.add_argument('--seed', type=int, default=0)
    ap.add_argument('--truth-log', help='write the ground truth (t, x, y, yaw, vx, vy, armed) to this CSV')
    ap.add_argument('--duration', type=float, help='stop after this many seconds')
    ap.add_argument('--watchdog', type=float, default=0.2, help='board host-watchdog default [s] (the host\'s CONFIG may set another)')
    ap.add_argument('--time-scale', type=float, default=1.0,
                    help='board seconds per wall second (1: real time; 0.25: four times slower)')
    ap.add_argument('--no-hold', action='store_true', help='run the physics before the first ARM too')
    ap.add_argument('--clock-offset', type=float, default=0.0,
                    help='the board clock reads this at its first period [s] (time since an earlier boot)')
    ap.add_argument('--clock-drift', type=float, default=0.0,
                    help='the board crystal\'s error [ppm]: + runs fast against the host')
    ap.add_argument('--clock-log', help='write (board time, host monotonic time) every 0.1 s to this CSV')
    ap.add_argument('--no-physics', action='store_true',
                    help='motors unplugged: sensors frozen at the start pose, no MuJoCo step (link benchmarks)')
    ap.add_argument('--priority', type=int, default=EMULATOR_PRIORITY,
                    help='SCHED_FIFO priority (the board has its own processor; 0: normal scheduling)')
    f = ap.add_argument_group('fault injection')
    f.add_argument('--corrupt', type=float, default=0.0, help='probability per board -> host byte of damage')
    f.add_argument('--corrupt-rx', type=float, default=0.0, help='probability per host -> board byte of damage')
    f.add_argument('--drop', type=float, default=0.0, help='fraction of board -> host frames dropped')
    f.add_argument('--latency', type=float, default=0.0, help='added board -> host delay [s]')
    f.add_argument('--disconnect-at', type=float, help='unplug at this time [s]')
    f.add_argument('--disconnect-for', type=float, default=1.0, help='... for this long [s]')
    f.add_argument('--reset-at', type=float, help='the board reboots at this time [s]')
    f.add_argument('--protocol-version', type=int, default=PROTOCOL_VERSION,
                   help=f'speak this protocol version (the host expects {PROTOCOL_VERSION}; the frames\' '
                        'version byte is swapped between the firmware and the wire)')
    f.add_argument('--garbage', action='store_true', help='not the board: send random bytes')
    return ap.parse_args(argv)


def main(argv=None) -> int:
    args = parse_args(argv)
    try:
        faults = FaultSpec(corrupt_rate=args.corrupt, corrupt_rx_rate=args.corrupt_rx, drop_rate=args.drop, latency=args.latency,
                           disconnect_at=args.disconnect_at, disconnect_for=args.disconnect_for,
                           reset_at=args.reset_at, version=args.protocol_version, garbage=args.garbage)
        config = EmulatorConfig(speed=args.speed, seed=args.seed, link=args.link, truth_log=args.truth_log,
                                duration=args.duration, hold_until_armed=not args.no_hold,
                                watchdog=args.watchdog, time_scale=args.time_scale,
                                physics=not args.no_physics, clock_offset=args.clock_offset,
                                clock_drift=args.clock_drift * 1e-6, clock_log=args.clock_log)
    except ValueError as err:
        print(f'board_emulator: {err}', file=sys.stderr)
        return 2
    if faults.disconnect_at is not None and not config.link:
        print('board_emulator: --disconnect-at needs --link (the pty gets a new name on reconnect)',
              file=sys.stderr)
        return 2
    print(f'board_emulator: {set_priority(args.priority)}', flush=True)
    try:
        emulator = BoardEmulator(config, faults, log=lambda text: print(text, flush=True))
    except ValueError as err:           # board parameters the firmware refuses (e.g. --watchdog 0)
        print(f'board_emulator: {err}', file=sys.stderr)
        return 2
    for sig in (signal.SIGINT, signal.SIGTERM):
        signal.signal(sig, lambda *_: emulator.stop())
    emulator.run()
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
