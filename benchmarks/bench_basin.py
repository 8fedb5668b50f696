"""The basin Monte Carlo's bar: at least 200 trials per speed at 5 speeds in under 10 minutes.

    source scripts/env.sh && python benchmarks/bench_basin.py [--trials 210] [--out out/bench_basin]

Runs ``lls_sim_run basin`` on the local pool (both cores) into a fresh directory and prints the
wall time against the 600 s bar, with the trial rate and, measured in the same run, the standalone
closed loop's real-time factor (the machine's speed varies by up to 2x from minute to minute: the
ratio says how much of a miss is the machine).
"""
from __future__ import annotations

import argparse
import shutil
import sys
import time
from pathlib import Path


def standalone_rtf(duration: float = 5.0) -> float:
    from lls_sim.mujoco_model.runner import RunConfig, run

    result = run(RunConfig(speed=1.0, duration=duration, record=False))
    return duration / result.wall_time


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--trials", type=int, default=210, help="per speed")
    ap.add_argument("--speeds", type=float, nargs="+", default=[0.6, 0.8, 1.0, 1.2, 1.4])
    ap.add_argument("--out", default="out/bench_basin")
    args = ap.parse_args()
    from lls_sim.basin.monte_carlo import monte_carlo

    out = Path(args.out)
    shutil.rmtree(out, ignore_errors=True)
    before = standalone_rtf()
    start = time.perf_counter()
    rows = monte_carlo(args.speeds, args.trials, out, progress=sys.stderr)
    wall = time.perf_counter() - start
    after = standalone_rtf()
    n = len(rows)
    print(f"basin Monte Carlo: {n} trials ({n // len(args.speeds)} per speed at {len(args.speeds)} speeds) "
          f"in {wall:.0f} s = {wall / 600:.2f} of the 10 min bar; {n / wall:.2f} trials/s")
    print(f"standalone loop before / after: {before:.1f}x / {after:.1f}x real time")
    return 0 if wall < 600 else 1


if __name__ == "__main__":
    raise SystemExit(main())
