#!/usr/bin/env python3
"""The machine's floor for the real-time bar: a 1 ms task with nothing to do, paced like the simulated board.

The simulated board counts a period late when it is stepped after the next
period has begun (``RealtimePacer``). This probe runs the same pacer at
SCHED_FIFO, one priority above the board (where the user may), and does no
work in its periods: what it misses is what this machine's scheduling and
hypervisor take, whatever the code. Run beside a real-time graph, it tells
how much of the graph's figure is the machine's.

    python benchmarks/wakeup_floor.py [--duration S] [--priority N]

:func:`start_floor_probe` runs it in a child process beside another benchmark
(bench_graph.py starts it when the real-time graph is armed) and
:func:`floor_result` stops it and reads its counts.
"""
from __future__ import annotations

import argparse
import multiprocessing
import time


def measure_floor(duration: float, priority: int, period: float = 0.001, stop=None) -> dict:
    """Pace ``period`` periods doing nothing for ``duration`` s (or until ``stop``, an Event, is set);
    the pacer's counts and the scheduling."""
    from lls_sim.realtime_priority import set_priority
    from lls_sim.bridge.realtime_pacer import RealtimePacer

    scheduling = set_priority(priority)
    pacer = RealtimePacer(period)
    start = time.monotonic()
    pacer.restart(start)
    while not (stop is not None and stop.is_set()):
        now = time.monotonic()
        if now - start >= duration:
            break
        pacer.due(now)
        pause = pacer.next_wake() - time.monotonic()
        if pause > 0.0:
            time.sleep(pause)
    return {'periods': pacer.stepped, 'late': pacer.late, 'skipped': pacer.skipped, 'scheduling': scheduling}


def on_time_share(result: dict) -> float:
    """Share of the probe's periods on time [0, 1]."""
    total = result['periods'] + result['skipped']
    return (result['periods'] - result['late']) / max(total, 1)


def _child(conn, stop, priority: int) -> None:
    conn.send(measure_floor(float('inf'), priority, stop=stop))
    conn.close()


def start_floor_probe(priority: int = 21):
    """The probe in a child process until :func:`floor_result` is called with the returned handle."""
    ctx = multiprocessing.get_context('spawn')
    parent, child = ctx.Pipe(duplex=False)
    stop = ctx.Event()
    proc = ctx.Process(target=_child, args=(child, stop, priority), name='wakeup_floor', daemon=True)
    proc.start()
    child.close()
    return proc, parent, stop


def floor_result(handle, timeout: float = 10.0):
    """Stop the probe; its result (dict), or None if it did not report within ``timeout`` s."""
    proc, conn, stop = handle
    stop.set()
    result = conn.recv() if conn.poll(timeout) else None
    proc.join(timeout=5.0)
    if proc.is_alive():
        proc.terminate()
        proc.join(timeout=5.0)
    return result


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    ap.add_argument('--duration', type=float, default=10.0, help='seconds to pace')
    ap.add_argument('--priority', type=int, default=21, help='SCHED_FIFO priority (0: normal scheduling)')
    ap.add_argument('--smoke', action='store_true', help='a short run: the script runs and prints its figures (the suite runs it; the figures mean nothing)')
    args = ap.parse_args()
    if args.smoke:
        args.duration = 0.3
    r = measure_floor(args.duration, args.priority)
    print(f'1 ms periods with no work, {r["scheduling"]}: {100 * on_time_share(r):.2f} % of '
          f'{r["periods"] + r["skipped"]} on time ({r["late"]} late, {r["skipped"]} skipped)')


if __name__ == '__main__':
    main()
