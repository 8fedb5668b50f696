#!/usr/bin/env python3
"""Benchmark of the node graph with the servo on the (simulated) board: prints the figures, asserts nothing.

All in one run, so the ratios compare like with like on this noisy machine:

1. **Raw mj_step**: MuJoCo alone on the robot's model (the floor).
2. **Standalone closed loop**: the plant and the firmware's servo in C, the
   host's gait controller at its events (lls_sim.mujoco_model.runner), and its
   ratio to 1 (bar >= 0.7).
3. **Lockstep graph**, in its default layout (the bridge and the four
   lls_control nodes in one process; then, for comparison, one process per
   node and the controllers composed): the real-time factor from the supervisor's summary, and its ratio to 2,
   measured again just before and just after each run (the machine's speed
   swings by up to 2x within a minute here; the mean of the two brackets the
   graph's run). Each layout runs ``--repeats`` times (3): the median ratio
   and each run's are printed.
4. **Real time**, one process per node, normal priority: the share of 1 ms
   physics periods stepped on time, the gait's speed against the lockstep
   run's, and the CPU of the ROS processes (the simulated board, the
   bridge's child process that runs the servo and the physics, shown apart:
   on the robot that work is the board's), and the machine's floor for the
   periods measured meanwhile (wakeup_floor.py: the same pacer with no work).

Usage (after scripts/setup.sh; source scripts/env.sh):
    python benchmarks/bench_graph.py [--duration S] [--layouts one-process,separate,composed] [--repeats N]
"""
import argparse
import os
import statistics
import sys
import time
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(Path(__file__).resolve().parent))
from process_cpu import machine_cpu_times, steal_share  # noqa: E402
from stack_run import LAYOUTS, LOCKSTEP_DEFAULT, run_stack  # noqa: E402
from wakeup_floor import floor_result, on_time_share, start_floor_probe  # noqa: E402


SETTLE = 2.0    # wait after a graph run before measuring the standalone loop again [s]


@dataclass
class LockstepRun:
    """One lockstep run between two runs of the standalone loop (real-time factors, x)."""

    summary: dict
    loop_before: float
    loop_after: float

    @property
    def ratio(self):
        """The graph's real-time factor against the mean of the loop's around it; None if it failed."""
        if 'error' in self.summary:
            return None
        return self.summary['real_time_factor'] / (0.5 * (self.loop_before + self.loop_after))


def lockstep_run(duration: float, layout: str, loop_before: float) -> LockstepRun:
    """One lockstep run of ``layout``, then the standalone loop again."""
    s = run_stack(duration, 'lockstep', 90, layout)
    time.sleep(SETTLE)                          # the graph's processes are gone, their exits done
    return LockstepRun(s, loop_before, physics_and_standalone(duration)[1])


def physics_and_standalone(duration: float, chunk: int = 250) -> tuple:
    """(raw mj_step, standalone closed loop) real-time factors over the same robot time.

    Raw: ``mujoco.mj_step`` alone on the robot's model, from the running gait's state, under the
    actuator inputs it had (the floor any loop on this model has). The loop: lls_sim's SimLoop,
    its periods in C (the plant and the firmware's servo), the host's gait controller at its events.
    The two are stepped in alternating chunks of ``chunk`` periods, so both see the same load of
    this shared machine and their ratio is fair.
    """
    import copy

    import mujoco

    from lls_sim.mujoco_model.robot_sim import RobotSim
    from lls_sim.mujoco_model.sim_loop import SimLoop
    from lls_sim.mujoco_model.gaits import gait_for_speed

    gait, _ = gait_for_speed(1.0)
    n = int(round(duration * 1000))
    loop = SimLoop(RobotSim(), gait)
    loop.run_until(1)                           # the plant has set the actuators once
    model, raw = loop.sim.model, copy.copy(loop.sim.data)
    substeps = loop.sim.substeps
    wall_physics = wall_loop = 0.0
    for k in range(n // chunk):
        t0 = time.perf_counter()
        for _ in range(chunk * substeps):
            mujoco.mj_step(model, raw)
        t1 = time.perf_counter()
        loop.run_until(1 + (k + 1) * chunk)
        wall_physics += t1 - t0
        wall_loop += time.perf_counter() - t1
    robot = (n // chunk) * chunk / 1000.0
    return robot / wall_physics, robot / wall_loop


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    ap.add_argument('--duration', type=float, default=10.0, help='robot time per run [s]')
    ap.add_argument('--layouts', default='one-process,separate,composed',
                    help='the bar is on the first; the lockstep default is ' + LOCKSTEP_DEFAULT)
    ap.add_argument('--repeats', type=int, default=3,
                    help='lockstep runs per layout, each between two runs of the standalone loop')
    ap.add_argument('--smoke', action='store_true', help='a short run: the script runs and prints its figures (the suite runs it; the figures mean nothing)')
    args = ap.parse_args()
    if args.smoke:
        args.duration, args.layouts, args.repeats = 1.0, LOCKSTEP_DEFAULT, 1
    print(f'node graph benchmark: {os.cpu_count()} cores, load {os.getloadavg()[0]:.1f}, '
          f'{args.duration:g} s of robot time per run')
    physics, standalone = physics_and_standalone(args.duration)
    print(f'raw mujoco.mj_step on the robot\'s model: {physics:.2f}x real time')
    print(f'standalone closed loop (the plant and the firmware\'s servo in C, the host at its events): '
          f'{standalone:.2f}x real time, {standalone / physics:.2f} of raw mj_step (bar >= 0.7)')
    lockstep_speed = None
    loop_speed = standalone                     # the standalone loop's latest figure
    for k, layout in enumerate(args.layouts.split(',')):
        runs = []
        for _ in range(args.repeats):
            runs.append(lockstep_run(args.duration, layout, loop_speed))
            loop_speed = runs[-1].loop_after
        failed = [r.summary for r in runs if r.ratio is None]
        if failed:
            print(f'lockstep, {LAYOUTS[layout][1]}: FAILED: {failed[0]["error"]!r}')
            continue
        if lockstep_speed is None:
            lockstep_speed = runs[0].summary['mean_speed']
        each = ', '.join(f'{r.ratio:.2f} ({r.summary["real_time_factor"]:.2f}x; the loop {r.loop_before:.2f}x '
                         f'before, {r.loop_after:.2f}x after)' for r in runs)
        gaits = sorted({(r.summary['strides'], round(r.summary['mean_speed'], 3), r.summary['plans_late'])
                        for r in runs})
        name = LAYOUTS[layout][1] + (' (the default)' if layout == LOCKSTEP_DEFAULT else '')
        print(f'lockstep, {name}: {statistics.median(r.ratio for r in runs):.2f} '
              f'of the standalone loop, median of {len(runs)} ({"bar >= 0.5" if k == 0 else "for comparison"}): {each}; '
              + '; '.join(f'{n} strides at {v:.3f} m/s, {late} plans late' for n, v, late in gaits))
    before = machine_cpu_times()
    probe = []
    s = run_stack(args.duration, 'realtime', 91, 'separate', on_armed=lambda: probe.append(start_floor_probe()))
    stolen = steal_share(before, machine_cpu_times())
    floor = floor_result(probe[0]) if probe else None
    if 'error' in s:
        print(f'realtime, one process per node: FAILED: {s["error"]!r}')
        return 0
    periods, late = s['periods'], s['periods_late']
    print(f'realtime, one process per node, normal priority: {100.0 * (periods - late) / max(periods, 1):.2f} % '
          f'of {periods} physics periods on time (bar >= 99.9 %); {s["strides"]} strides at '
          f'{s["mean_speed"]:.3f} m/s' + (f', {100 * (s["mean_speed"] / lockstep_speed - 1):+.2f} % against '
                                          'lockstep (bar within 3 %)' if lockstep_speed else '')
          + f', {s["plans_late"]} plans late' + (f'; {s["ended"]}' if 'ended' in s else '')
          + f'; the VM\'s steal time meanwhile {100 * stolen:.1f} % of its CPU time')
    if floor is not None:
        print(f'the machine\'s floor meanwhile (benchmarks/wakeup_floor.py: the same pacer with no work, '
              f'{floor["scheduling"]}): {100 * on_time_share(floor):.2f} % of {floor["periods"]} periods on time')
    if 'cpu' in s:
        total = sum(s['cpu'].values())
        each = ', '.join(f'{k} {100 * v:.1f}' for k, v in sorted(s['cpu'].items()))
        print(f'realtime CPU of the ROS processes: {100 * total:.1f} % of one core (bar <= 30 %: {each}); '
              f'the simulated board (servo + physics, a child process of the bridge: the board\'s '
              f'processor on the robot) {100 * s["physics_cpu"]:.1f} %')
    return 0


if __name__ == '__main__':
    sys.exit(main())
