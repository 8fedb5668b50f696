#!/usr/bin/env python3
"""Soak: the whole graph against the board emulator at full speed for 10 minutes, 1 % corruption both ways.

Prints, asserts nothing (not in CI: it takes the run's length). A run is
good when the robot never fell (the emulator's truth log: the gait's speed
to the end, the bridge armed to the end), no process raised an unhandled
exception (no Traceback in any log), and every process's memory stayed
flat: RSS growth under 5 MB between the first minute and the end, for each
ROS process and the emulator.

Usage (after scripts/setup.sh; source scripts/env.sh):
    python benchmarks/soak_hil.py [--duration 600] [--corrupt 0.01]
"""
import argparse
import math
import os
import sys
import tempfile
import threading
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from bench_hil import start_emulator  # noqa: E402
from stack_run import rss_bytes, run_stack  # noqa: E402

RSS_BAR = 5 * 1024 * 1024


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    ap.add_argument('--duration', type=float, default=600.0, help='robot time [s]')
    ap.add_argument('--corrupt', type=float, default=0.01, help='share of bytes corrupted each way')
    ap.add_argument('--warm-up', type=float, default=60.0, help='RSS is compared from this long after arming [s]')
    ap.add_argument('--smoke', action='store_true', help='a short run: the script runs and prints its figures (the suite runs it; the figures mean nothing)')
    args = ap.parse_args()
    if args.smoke:
        args.duration, args.warm_up = 2.0, 0.5
    from lls_sim.board.emulator import TruthLog
    print(f'soak: {args.duration:g} s at 1.0 m/s, emulator at time scale 1.0, {100 * args.corrupt:g} % of the '
          f'bytes corrupted both ways; load {os.getloadavg()[0]:.1f}', flush=True)
    with tempfile.TemporaryDirectory() as tmp:
        emulator, link, truth = start_emulator(tmp, args.duration, ['--corrupt', str(args.corrupt),
                                                                    '--corrupt-rx', str(args.corrupt)])
        emu_rss = []

        def sample_emulator():
            start = time.monotonic()
            while emulator.poll() is None:
                if time.monotonic() - start > args.warm_up:
                    emu_rss.append(rss_bytes(emulator.pid))
                time.sleep(5.0)
        sampler = threading.Thread(target=sample_emulator, daemon=True)
        sampler.start()
        try:
            s = run_stack(args.duration, 'realtime', 95, 'separate', ['--backend', 'serial', '--port', link],
                          warm_up=args.warm_up)
        finally:
            emulator.terminate()
            emulator.wait(timeout=30)
        strides, speed, robot_time = TruthLog.gait(truth) if os.path.exists(truth) else (0, math.nan, 0.0)
        emu_log = Path(tmp, 'emulator.log').read_text(errors='replace')
    logs = dict(s.get('logs', {}), emulator=emu_log)
    tracebacks = [name for name, text in logs.items() if 'Traceback' in text]
    growth = dict(s.get('rss_growth', {}))
    if len(emu_rss) >= 2:
        growth['emulator'] = emu_rss[-1] - emu_rss[0]
    bridge = s.get('bridge', {})
    print(f'robot time {robot_time:.1f} s, {strides} strides at {speed:.3f} m/s; bridge {bridge.get("state")} '
          f'({bridge.get("stop_reason") or "no safe stop"}); run {"ended early: " + s["ended"] if "ended" in s else "complete"}')
    print(f'link: bad frames {bridge.get("bad_frames", "?")}, plans late {s.get("plans_late", "?")}, '
          f'refused {s.get("plans_rejected", "?")}')
    print('unhandled exceptions: ' + (', '.join(tracebacks) if tracebacks else 'none'))
    print('RSS growth: ' + ', '.join(f'{k} {v / 1e6:+.2f} MB' for k, v in sorted(growth.items()))
          + f' (bar < 5 MB each: {"met" if growth and max(growth.values()) < RSS_BAR else "NOT met"})')
    return 0


if __name__ == '__main__':
    sys.exit(main())
