"""The basin Monte Carlo's bar: 5 x 210 trials in at most 90 s (issue 28), against its physics floor.

    source scripts/env.sh && python benchmarks/bench_basin.py [--trials 210] [--out out/bench_basin] [--smoke]

Runs ``lls_sim_run basin`` on the local pool (both cores) into a fresh directory and prints the
wall time against the 90 s bar, with the trial rate and, measured in the same run, raw
``mujoco.mj_step``'s real-time factor on the robot's model and the floor it sets: every trial's
robot time (settle + recovery, 7 s) stepped by raw mj_step on both cores. The machine's speed
varies by up to 2x from minute to minute: the ratio to the floor says how much of a miss is the
machine. ``--smoke``: 2 trials per speed at one speed, to check that the script runs.
"""
from __future__ import annotations

import argparse
import shutil
import sys
import time
from pathlib import Path


BAR = 90.0               # [s] for 5 x 210 trials
TRIAL_ROBOT_TIME = 7.0   # [s]: settle 3 + recovery 4 (lls_sim.basin.mujoco_trial.TrialSpec)


def raw_mj_step_rtf(duration: float = 5.0) -> float:
    """Raw mujoco.mj_step's real-time factor on the robot's model, from the running gait's state."""
    import copy

    import mujoco

    from lls_sim.mujoco_model.robot_sim import RobotSim
    from lls_sim.mujoco_model.runner import ClosedLoop, gait_for_speed

    loop = ClosedLoop(RobotSim(), gait_for_speed(1.0)[0])
    loop.run_until(1)
    model, data = loop.sim.model, copy.copy(loop.sim.data)
    steps = int(round(duration / model.opt.timestep))
    start = time.perf_counter()
    for _ in range(steps):
        mujoco.mj_step(model, data)
    return duration / (time.perf_counter() - start)


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--trials", type=int, default=210, help="per speed")
    ap.add_argument("--speeds", type=float, nargs="+", default=[0.6, 0.8, 1.0, 1.2, 1.4])
    ap.add_argument("--out", default="out/bench_basin")
    ap.add_argument("--smoke", action="store_true", help="2 trials at 1.0 m/s: the script runs, no figure")
    args = ap.parse_args()
    if args.smoke:
        args.trials, args.speeds = 2, [1.0]
    from lls_sim.basin.monte_carlo import monte_carlo

    out = Path(args.out)
    shutil.rmtree(out, ignore_errors=True)
    before = raw_mj_step_rtf()
    start = time.perf_counter()
    rows = monte_carlo(args.speeds, args.trials, out, progress=sys.stderr)
    wall = time.perf_counter() - start
    after = raw_mj_step_rtf()
    n = len(rows)
    raw = 0.5 * (before + after)
    floor = n * TRIAL_ROBOT_TIME / (2 * raw)
    bar = BAR * n / 1050
    print(f"basin Monte Carlo: {n} trials ({n // len(args.speeds)} per speed at {len(args.speeds)} speeds) "
          f"in {wall:.1f} s = {wall / bar:.2f} of the bar ({bar:.0f} s for {n} trials; 90 s for 1050); "
          f"{n / wall:.2f} trials/s")
    print(f"raw mj_step before / after: {before:.1f}x / {after:.1f}x real time; the physics floor of {n} trials "
          f"of {TRIAL_ROBOT_TIME:g} s on 2 cores: {floor:.1f} s; the run took {wall / floor:.2f}x the floor")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
