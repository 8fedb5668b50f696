#!/usr/bin/env python3
"""Benchmark of the ROS node graph (prints figures; not a test).

1. Lockstep real-time factor of the whole graph at a 1 kHz control rate
   (robot time / wall time, from the supervisor's summary), with the
   EventsExecutor the nodes use and with rclpy's SingleThreadedExecutor,
   one process per node, the controllers composed, and the bridge with the
   controllers in one process (--one-process), at normal priority (the
   lockstep default) and with the 1 kHz path at SCHED_FIFO 10.
2. Real-time mode: p50 / p99 latency from a /joint_states sample to the
   command that answers it (measured in the bridge; late answers count),
   and the share of 1 kHz ticks whose commands arrived before the next tick.

Usage (after scripts/setup.sh):  python benchmarks/bench_graph.py [--duration S]
"""
import argparse
import json
import os
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


LAYOUTS = {'separate': ([], 'one process per node'), 'composed': (['--composed'], 'controllers composed'),
           'one-process': (['--one-process'], 'bridge + controllers in one process')}


def run(duration: float, mode: str, executor: str, domain: int, layout: str = 'separate',
        rt_priority: str = 'auto') -> dict:
    env = dict(os.environ, ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST', ROS_DOMAIN_ID=str(domain),
               LLS_EXECUTOR=executor)
    with tempfile.TemporaryDirectory() as tmp:
        cmd = [str(ROOT / 'scripts' / 'run_stack.sh'), '--duration', str(duration), '--mode', mode,
               '--log-dir', tmp, '--rt-priority', rt_priority] + LAYOUTS[layout][0]
        proc = subprocess.run(cmd, env=env, capture_output=True, text=True, timeout=60 + 60 * duration)
        summary = Path(tmp, 'summary.json')
        if not summary.exists():
            return {'error': (proc.stdout + proc.stderr)[-600:]}
        result = json.loads(summary.read_text())
        if proc.returncode != 0:
            result['ended'] = f'run ended early (exit {proc.returncode}, bridge state {result["bridge"].get("state")})'
        return result


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    ap.add_argument('--duration', type=float, default=10.0, help='robot time per run [s]')
    args = ap.parse_args()
    print(f'node graph benchmark: {os.cpu_count()} cores, {args.duration:g} s of robot time per run')

    fifo = 'SCHED_FIFO 10' if subprocess.run(['chrt', '-f', '10', 'true'], capture_output=True).returncode == 0 \
        else 'normal priority (no chrt -f here)'
    # Lockstep runs at normal priority by default (--rt-priority auto); FIFO shown for comparison.
    variants = [('events', 'separate', 'off'), ('events', 'composed', 'off'), ('events', 'one-process', 'off'),
                ('events', 'separate', '10'), ('events', 'one-process', '10'), ('single', 'separate', 'off')]
    for executor, layout, rt in variants:
        label = f'{executor} executor, {LAYOUTS[layout][1]}, {fifo if rt == "10" else "normal priority"}'
        s = run(args.duration, 'lockstep', executor, 90, layout, rt)
        if 'error' in s:
            print(f'lockstep, {label}: FAILED: {s["error"]!r}')
            continue
        b = s['bridge']
        print(f'lockstep, {label}: real-time factor {s["real_time_factor"]:.2f} '
              f'({s["sim_time"]:.1f} s robot in {s["wall_time"]:.1f} s wall), tick round trip '
              f'p50 {b["latency_p50_ms"]} ms p99 {b["latency_p99_ms"]} ms, {s["strides"]} strides')

    for layout, rt in (('separate', '10'), ('composed', '10'), ('one-process', '10'), ('separate', 'off')):
        label = f'{LAYOUTS[layout][1]}, {fifo if rt == "10" else "normal priority"}'
        s = run(args.duration, 'realtime', 'events', 91, layout, rt)
        if 'error' in s:
            print(f'realtime, {label}: FAILED: {s["error"]!r}')
            continue
        b = s['bridge']
        ticks, late = int(b['ticks']), int(b['ticks_late'])
        print(f'realtime, {label}: sample->command latency p50 {b["latency_p50_ms"]} ms, '
              f'p99 {b["latency_p99_ms"]} ms; ticks on time {100.0 * (ticks - late) / max(ticks, 1):.2f}% '
              f'({late} of {ticks} late); mean speed {s["mean_speed"]:.3f} m/s, {s["strides"]} strides'
              + (f'; {s["ended"]}' if 'ended' in s else ''))
    return 0


if __name__ == '__main__':
    sys.exit(main())
