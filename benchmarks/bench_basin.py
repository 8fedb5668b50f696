"""The basin Monte Carlo's bar: 5 x 210 trials in at most 90 s (issue 28), against its physics floor.

    source scripts/env.sh && python benchmarks/bench_basin.py [--trials 210] [--out out/bench_basin] [--smoke]

Runs ``lls_sim_run basin`` on the local pool (both cores) into a fresh directory and prints the
wall time against the 90 s bar, with the trial rate and, measured in the same run, raw
``mujoco.mj_step``'s real-time factor on the robot's model and the floor it sets: the robot time
the trials step, by raw mj_step on both cores. A speed's trials share their settled start (run once
per worker and speed, lls_sim.basin.mujoco_trial.settled_gait); each trial then steps its push's
delay (its phase of the stride) and the 4 s of recovery, less if it falls. The floor printed
counts none as fallen (so a run with falls can take less); the floor of running each trial from
t = 0 (7 s each) is printed beside it. The
machine's speed varies by up to 2x from minute to minute: the ratio to the floor says how much of
a miss is the machine. ``--smoke``: 2 trials per speed at one speed, to check that the script runs.
"""
from __future__ import annotations

import argparse
import shutil
import sys
import time
from pathlib import Path


BAR = 90.0               # [s] for 5 x 210 trials
WORKERS = 2


def raw_mj_step_rtf(duration: float = 5.0) -> float:
    """Raw mujoco.mj_step's real-time factor on the robot's model, from the running gait's state."""
    import copy

    import mujoco

    from lls_sim.mujoco_model.robot_sim import RobotSim
    from lls_sim.mujoco_model.sim_loop import SimLoop
    from lls_sim.mujoco_model.gaits import gait_for_speed

    loop = SimLoop(RobotSim(), gait_for_speed(1.0)[0])
    loop.run_until(1)
    model, data = loop.sim.model, copy.copy(loop.sim.data)
    steps = int(round(duration / model.opt.timestep))
    start = time.perf_counter()
    for _ in range(steps):
        mujoco.mj_step(model, data)
    return duration / (time.perf_counter() - start)


def stepped_robot_time(args: list) -> tuple:
    """([s] robot time the trials of ``args`` step at most, [s] the same run each from t = 0)."""
    from lls_control.gait_table import GaitTable
    from lls_sim.basin.mujoco_trial import TrialSpec

    table, spec = GaitTable.default(), TrialSpec(1.0, args[0][1])
    speeds = {a[0] for a in args}
    stride = {v: 2.0 * table.lookup(v).step_period for v in speeds}
    starts = WORKERS * sum(spec.settle + 2.0 * stride[v] for v in speeds)    # settle, then <= 2 strides
    trials = sum(p.phase * stride[v] + spec.recovery for v, p, _ in args)
    return starts + trials, len(args) * (spec.settle + spec.recovery)


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--trials", type=int, default=210, help="per speed")
    ap.add_argument("--speeds", type=float, nargs="+", default=[0.6, 0.8, 1.0, 1.2, 1.4])
    ap.add_argument("--out", default="out/bench_basin")
    ap.add_argument("--smoke", action="store_true", help="2 trials at 1.0 m/s: the script runs, no figure")
    args = ap.parse_args()
    if args.smoke:
        args.trials, args.speeds = 2, [1.0]
    from lls_sim.basin.monte_carlo import monte_carlo, tasks

    out = Path(args.out)
    shutil.rmtree(out, ignore_errors=True)
    before = raw_mj_step_rtf()
    start = time.perf_counter()
    rows = monte_carlo(args.speeds, args.trials, out, progress=sys.stderr)
    wall = time.perf_counter() - start
    after = raw_mj_step_rtf()
    n = len(rows)
    raw = 0.5 * (before + after)
    robot_time, from_t0 = stepped_robot_time(tasks(args.speeds, args.trials))
    floor, floor_t0 = robot_time / (WORKERS * raw), from_t0 / (WORKERS * raw)
    bar = BAR * n / 1050
    print(f"basin Monte Carlo: {n} trials ({n // len(args.speeds)} per speed at {len(args.speeds)} speeds) "
          f"in {wall:.1f} s = {wall / bar:.2f} of the bar ({bar:.0f} s for {n} trials; 90 s for 1050); "
          f"{n / wall:.2f} trials/s")
    print(f"raw mj_step before / after: {before:.1f}x / {after:.1f}x real time; the physics floor on {WORKERS} "
          f"cores of the {robot_time:.0f} s of robot time the trials step if none falls: {floor:.1f} s; the run took "
          f"{wall / floor:.2f}x the floor (each trial from t = 0, {from_t0:.0f} s of robot time: {floor_t0:.1f} s)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
