#!/usr/bin/env python3
"""Processor-in-the-loop benchmark: the whole graph against the board's binary under QEMU (prints, asserts nothing).

Each run starts the PIL harness (scripts/board_pil.py: the firmware's PIL
build under qemu-system-arm, its UART0 on a pty, the MuJoCo robot on its
plant link, lockstep per 1 ms period, paced to the wall clock at the time
scale), then the whole graph, one process per node at normal priority, with
the hardware swap of the README (``run_stack.sh --backend serial --port
<pty>``) for ``--duration`` seconds of robot time. A run passes with at least
``--min-strides`` strides and a mean speed (the harness's ground-truth log)
within 3 % of the lockstep MuJoCo run's, measured once in the same benchmark,
as bench_hil.py judges the emulator, and with the board clock keeping pace
(at least 99 % of the wall clock's at the time scale: the harness pauses the
clock when a period overruns, so a machine that cannot hold the scale shows
there even when the gait, paused with it, is fine). Printed per run: strides, speed and its
ratio to lockstep, the time scale, the harness's per-period costs (round trip
SENSOR -> ACTUATOR, physics, the whole period's work, pauses of the board
clock), the CPU of QEMU's threads, of the harness and of the ROS processes.

``--scan`` looks for the highest time scale that holds: it starts at
``--time-scale`` and, while a run fails, tries the next lower scale of
``--scales``. ``--link-only`` measures the plant link alone first (no ROS, no
physics: the board held disarmed) on every channel, the reason a channel
cannot hold 1 kHz.

Usage (after scripts/setup.sh and scripts/build_firmware.sh; source scripts/env.sh):
    python benchmarks/bench_pil.py [--runs 3] [--duration 22] [--time-scale 1.0] [--channel eth]
    python benchmarks/bench_pil.py --channel uart1-socket --scan
    python benchmarks/bench_pil.py --link-only
"""
import argparse
import json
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

PIL = ROOT / 'scripts' / 'board_pil.py'
CHANNELS = ('eth', 'uart1-socket', 'uart1-pty')
#: A time scale holds when the gait passes and the board clock kept this share of the wall clock's pace
#: (the harness pauses the clock, board and robot together, when a period overran by two).
MIN_PACE = 0.99


def start_pil(tmp: str, duration: float, time_scale: float, channel: str, extra=()):
    link = os.path.join(tmp, 'board')
    truth, stats = os.path.join(tmp, 'truth.csv'), os.path.join(tmp, 'stats.json')
    cmd = [sys.executable, str(PIL), '--link', link, '--truth-log', truth, '--stats-json', stats,
           '--time-scale', str(time_scale), '--channel', channel, '--duration', str(duration + 60), *extra]
    log = open(os.path.join(tmp, 'pil.log'), 'w')
    proc = subprocess.Popen(cmd, stdout=log, stderr=subprocess.STDOUT)
    deadline = time.monotonic() + 60
    while not os.path.exists(link) and time.monotonic() < deadline and proc.poll() is None:
        time.sleep(0.1)
    return proc, link, truth, stats


def stop_pil(proc) -> None:
    proc.terminate()            # SIGTERM: the harness stops, stops QEMU by its PID, writes its stats
    try:
        proc.wait(timeout=30)
    except subprocess.TimeoutExpired:
        proc.kill()
        proc.wait()


def pil_run(duration: float, domain: int, min_strides: int, reference: float, time_scale: float,
            channel: str) -> dict:
    from lls_sim.board.emulator import TruthLog
    with tempfile.TemporaryDirectory() as tmp:
        pil, link, truth, stats_path = start_pil(tmp, duration / time_scale, time_scale, channel)
        before = machine_cpu_times()
        try:
            if not os.path.exists(link):
                s = {'error': 'the PIL harness never served: ' + Path(tmp, 'pil.log').read_text()[-600:]}
            else:
                s = run_stack(duration, 'realtime', domain, 'separate', ['--backend', 'serial', '--port', link])
        finally:
            stop_pil(pil)
        stolen = steal_share(before, machine_cpu_times())
        strides, speed, robot_time = TruthLog.gait(truth) if os.path.exists(truth) else (0, math.nan, 0.0)
        stats = json.loads(Path(stats_path).read_text()) if os.path.exists(stats_path) else {}
        log = Path(tmp, 'pil.log').read_text()
    pace = stats.get('pace') or 0.0
    ok = (strides >= min_strides and math.isfinite(speed) and abs(speed / reference - 1) <= 0.03
          and 'error' not in s and 'ended' not in s and pace >= MIN_PACE)
    return {'ok': ok, 'strides': strides, 'speed': speed, 'robot_time': robot_time, 'summary': s,
            'steal': stolen, 'stats': stats, 'log': log}


def costs(stats: dict) -> str:
    """The harness's per-period figures, one line."""
    if not stats:
        return 'no harness stats'
    rt, ph, busy = stats.get('round_trip', {}), stats.get('physics', {}), stats.get('busy', {})
    wall = stats.get('wall') or math.nan
    qemu = stats.get('qemu_cpu', {})
    vcpu = sum(v for k, v in qemu.items() if 'TCG' in k) / wall
    main_loop = qemu.get('qemu-system-arm', 0.0) / wall
    return (f'round trip {rt.get("mean_us", math.nan):.0f} us mean / {rt.get("median_us", math.nan):.0f} median / '
            f'{rt.get("p99_us", math.nan):.0f} p99, physics {ph.get("mean_us", math.nan):.0f} us, '
            f'period work {busy.get("mean_us", math.nan):.0f} us mean / {busy.get("p99_us", math.nan):.0f} p99, '
            f'{stats.get("pauses", "?")} pauses of the board clock (pace {stats.get("pace") or math.nan:.4f}); '
            f'CPU: QEMU vCPU {100 * vcpu:.0f} %, '
            f'QEMU main loop {100 * main_loop:.0f} %, harness {100 * stats.get("harness_cpu", math.nan) / wall:.0f} %')


def link_only(channel: str, seconds: float = 5.0) -> str:
    """The plant link's round trip alone: no host, no physics (the board disarmed), at full speed."""
    with tempfile.TemporaryDirectory() as tmp:
        stats_path = os.path.join(tmp, 'stats.json')
        r = subprocess.run([sys.executable, str(PIL), '--no-physics', '--channel', channel, '--duration',
                            str(seconds), '--stats-json', stats_path], capture_output=True, text=True,
                           timeout=seconds * 20 + 60)
        if not os.path.exists(stats_path):
            return f'failed: {(r.stdout + r.stderr)[-400:]!r}'
        return costs(json.loads(Path(stats_path).read_text()))


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    ap.add_argument('--runs', type=int, default=3)
    ap.add_argument('--duration', type=float, default=22.0, help='robot time per run [s]')
    ap.add_argument('--min-strides', type=int, default=60)
    ap.add_argument('--time-scale', type=float, default=1.0)
    ap.add_argument('--channel', choices=CHANNELS, default='eth')
    ap.add_argument('--scan', action='store_true', help='lower the time scale until a run passes')
    ap.add_argument('--scales', default='1.0,0.75,0.5,0.4,0.3,0.2', help='the time scales --scan tries')
    ap.add_argument('--link-only', action='store_true', help='first measure the plant link alone, every channel')
    ap.add_argument('--smoke', action='store_true', help='a short run: the script runs and prints its figures (the suite runs it; the figures mean nothing)')
    args = ap.parse_args()
    if args.smoke:
        args.runs, args.duration, args.min_strides = 1, 1.0, 1
    print(f'PIL benchmark: {os.cpu_count()} cores, load {os.getloadavg()[0]:.1f}; {args.runs} runs of '
          f'{args.duration:g} s of robot time, plant link {args.channel}, one process per node, normal priority')
    if args.link_only:
        for channel in CHANNELS:
            print(f'plant link {channel:>12} alone (5 s, no physics, no host): {link_only(channel)}')
    what, ref = reference_gait(args.duration, 93, args.smoke)
    if 'error' in ref:
        print(f'{what} run FAILED: {ref["error"]!r}')
        return 1
    reference = ref['mean_speed']
    print(f'{what}: {ref["strides"]} strides at {reference:.3f} m/s')
    scales = [args.time_scale] + [s for s in (float(v) for v in args.scales.split(',')) if s < args.time_scale]
    for scale in scales if args.scan else [args.time_scale]:
        passed = 0
        for k in range(args.runs):
            r = pil_run(args.duration, 95, args.min_strides, reference, scale, args.channel)
            s = r['summary']
            cpu = sum(s.get('cpu', {}).values())
            passed += r['ok']
            print(f'time scale {scale:g}, run {k + 1}: {"pass" if r["ok"] else "FAIL"}: {r["strides"]} strides in '
                  f'{r["robot_time"]:.1f} s at {r["speed"]:.3f} m/s ({100 * (r["speed"] / reference - 1):+.2f} % '
                  f'against lockstep), {s.get("plans_late", "?")} plans late, ROS processes {100 * cpu:.1f} % of '
                  f'a core, VM steal {100 * r["steal"]:.1f} %'
                  + (f'; {s["ended"]}' if 'ended' in s else '') + (f'; {s["error"][-300:]!r}' if 'error' in s else ''))
            print(f'    {costs(r["stats"])}')
            if not r['ok'] and args.scan:
                break
        print(f'time scale {scale:g}: passed {passed} of {args.runs}')
        if passed == args.runs:
            if args.scan:
                print(f'highest time scale that holds (of {scales}): {scale:g}')
            break
    return 0


if __name__ == '__main__':
    sys.exit(main())
