"""The lockstep bridge core as the bridge node drives it, outside ROS, against the standalone loop (prints
figures; not a test).

    python benchmarks/bench_bridge_core.py [--duration 4] [--rounds 3] [--max-periods 20] [--profile]

Each round runs the standalone loop (sim_loop.SimLoop.run_until: the same core and backend with no
sensor samples, the periods in C, the host at the events), then the bridge core (BridgeCore.step_lockstep over the MujocoBackend, sampled as the bridge
node samples: 200 Hz, ground truth every 4th sample), driven as the bridge node drives it (chunks of
``--max-periods``, a poll after each) with the plans of a GaitController given at once, then the
standalone loop again; the round's ratio is the core's real-time factor over the mean of the two
loops'. No ROS: the graph's publishing and its waits for the plan chain come on top
(benchmarks/bench_graph.py). ``--profile``: cProfile of one core run instead.
"""
from __future__ import annotations

import argparse
import cProfile
import pstats
import statistics
import time

from lls_control.controller_config import ControllerConfig
from lls_sim.bridge.bridge_core import BridgeCore, BridgeParams
from lls_sim.mujoco_model.mujoco_backend import MujocoBackend
from lls_sim.mujoco_model.robot_sim import RobotSim
from lls_sim.mujoco_model.sim_loop import SimLoop


def standalone(duration: float, gait) -> float:
    """Wall seconds per robot second of the standalone loop."""
    loop = SimLoop(RobotSim(seed=0), gait)
    start = time.perf_counter()
    loop.run_until(int(round(duration * 1000)))
    return (time.perf_counter() - start) / duration


def lockstep(duration: float, max_periods: int) -> float:
    """Wall seconds per robot second of the bridge core, the host answering each event at once."""
    backend = MujocoBackend(1.0, seed=0, sample_decimation=5, truth_decimation=4)    # as the bridge node
    core = BridgeCore(backend, BridgeParams(lockstep=True))
    host = ControllerConfig().gait_controller(backend.gait)
    for stance, swing in host.initial_plans().values():
        core.on_plan(stance)
        core.on_plan(swing)
    core.arm(time.monotonic())
    start = time.perf_counter()
    while backend.time < duration:
        core.step_lockstep(time.monotonic(), max_periods=max_periods)
        for event in backend.poll().events:
            for plan in host.on_event(event):
                core.on_plan(plan)
    return (time.perf_counter() - start) / backend.time


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument('--duration', type=float, default=4.0, help='robot time per run [s]')
    ap.add_argument('--rounds', type=int, default=3)
    ap.add_argument('--max-periods', type=int, default=20, help='periods per step_lockstep call')
    ap.add_argument('--profile', action='store_true')
    ap.add_argument('--smoke', action='store_true', help='a short run: the script runs and prints its figures (the suite runs it; the figures mean nothing)')
    args = ap.parse_args()
    if args.smoke:
        args.duration, args.rounds = 0.3, 1
    if args.profile:
        profile = cProfile.Profile()
        profile.runcall(lockstep, args.duration, args.max_periods)
        pstats.Stats(profile).sort_stats('tottime').print_stats(25)
        return
    gait = MujocoBackend(1.0, seed=0).gait
    ratios = []
    for _ in range(args.rounds):
        before = standalone(args.duration, gait)
        core = lockstep(args.duration, args.max_periods)
        after = standalone(args.duration, gait)
        ratios.append(0.5 * (before + after) / core)
        print(f'standalone {1e3 * before:5.1f} / {1e3 * after:5.1f} ms per robot s, bridge core '
              f'{1e3 * core:5.1f} ms: ratio {ratios[-1]:.3f}')
    print(f'median ratio (bridge core / standalone loop, real-time factors) {statistics.median(ratios):.3f}')


if __name__ == '__main__':
    main()
