#!/usr/bin/env python3
"""Hardware-in-the-loop benchmark: the whole graph against the board emulator at full speed (prints, asserts nothing).

Each run starts the board emulator on a pty at time scale 1.0 (its
firmware runs the leg servo; MuJoCo plays the robot), then the whole graph,
one process per node, at normal priority, with the hardware swap of the
README (``run_stack.sh --backend serial --port <pty>``) for ``--duration``
seconds of robot time. A run passes with at least ``--min-strides`` strides
and a mean speed (the emulator's ground-truth log) within 3 % of the
lockstep MuJoCo run's, measured once in the same benchmark. Also printed:
the CPU of the ROS processes (summed, in % of one core) while armed.

Usage (after scripts/setup.sh; source scripts/env.sh):
    python benchmarks/bench_hil.py [--runs 10] [--duration 22]
"""
import argparse
import math
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from process_cpu import machine_cpu_times, steal_share  # noqa: E402
from stack_run import ROOT, reference_gait, run_stack  # noqa: E402


def start_emulator(tmp: str, duration: float, extra=()):
    link = os.path.join(tmp, 'board')
    truth = os.path.join(tmp, 'truth.csv')
    cmd = [sys.executable, str(ROOT / 'scripts' / 'board_emulator.py'), '--link', link, '--truth-log', truth,
           '--duration', str(duration + 60), *extra]
    proc = subprocess.Popen(cmd, stdout=open(os.path.join(tmp, 'emulator.log'), 'w'), stderr=subprocess.STDOUT)
    deadline = time.monotonic() + 30
    while not os.path.exists(link) and time.monotonic() < deadline and proc.poll() is None:
        time.sleep(0.1)
    return proc, link, truth


def hil_run(duration: float, domain: int, min_strides: int, reference: float) -> dict:
    from lls_sim.board.emulator import TruthLog
    with tempfile.TemporaryDirectory() as tmp:
        emulator, link, truth = start_emulator(tmp, duration)
        before = machine_cpu_times()
        try:
            s = run_stack(duration, 'realtime', domain, 'separate', ['--backend', 'serial', '--port', link])
        finally:
            emulator.terminate()
            emulator.wait(timeout=30)
        stolen = steal_share(before, machine_cpu_times())
        strides, speed, robot_time = TruthLog.gait(truth) if os.path.exists(truth) else (0, math.nan, 0.0)
    ok = (strides >= min_strides and math.isfinite(speed) and abs(speed / reference - 1) <= 0.03
          and 'error' not in s and 'ended' not in s)
    return {'ok': ok, 'strides': strides, 'speed': speed, 'robot_time': robot_time, 'summary': s, 'steal': stolen}


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    ap.add_argument('--runs', type=int, default=10)
    ap.add_argument('--duration', type=float, default=22.0, help='robot time per run [s]')
    ap.add_argument('--min-strides', type=int, default=60)
    ap.add_argument('--smoke', action='store_true', help='a short run: the script runs and prints its figures (the suite runs it; the figures mean nothing)')
    args = ap.parse_args()
    if args.smoke:
        args.runs, args.duration, args.min_strides = 1, 1.0, 1
    print(f'HIL benchmark: {os.cpu_count()} cores, load {os.getloadavg()[0]:.1f}; {args.runs} runs of '
          f'{args.duration:g} s, emulator at time scale 1.0, one process per node, normal priority')
    what, ref = reference_gait(args.duration, 93, args.smoke)
    if 'error' in ref:
        print(f'{what} run FAILED: {ref["error"]!r}')
        return 1
    reference = ref['mean_speed']
    print(f'{what}: {ref["strides"]} strides at {reference:.3f} m/s')
    passed, cpus = 0, []
    for k in range(args.runs):
        r = hil_run(args.duration, 94, args.min_strides, reference)
        s = r['summary']
        cpu = sum(s.get('cpu', {}).values())
        if 'cpu' in s:
            cpus.append(cpu)
        passed += r['ok']
        plans_late = s.get('plans_late', '?')
        print(f'run {k + 1}: {"pass" if r["ok"] else "FAIL"}: {r["strides"]} strides in {r["robot_time"]:.1f} s '
              f'at {r["speed"]:.3f} m/s ({100 * (r["speed"] / reference - 1):+.2f} % against lockstep), '
              f'{plans_late} plans late, ROS processes {100 * cpu:.1f} % of a core, '
              f'VM steal {100 * r["steal"]:.1f} %'
              + (f'; {s["ended"]}' if 'ended' in s else '') + (f'; {s["error"][-300:]!r}' if 'error' in s else ''))
    print(f'passed {passed} of {args.runs} (bar: 10 of 10); CPU of the ROS processes '
          f'{100 * min(cpus):.1f}-{100 * max(cpus):.1f} % of one core (bar <= 30 %)' if cpus else
          f'passed {passed} of {args.runs}')
    return 0


if __name__ == '__main__':
    sys.exit(main())
