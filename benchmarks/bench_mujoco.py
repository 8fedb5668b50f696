"""Real-time factor of the standalone closed loop (no rendering, no logging), one core.

    PYTHONPATH=ros2_ws/src/lls_control:ros2_ws/src/lls_sim .venv/bin/python benchmarks/bench_mujoco.py [--duration 10]

Prints three layers so the cost is attributable:
  physics   mujoco.mj_step alone, 2 substeps per 1 ms control period (the floor);
  RobotSim  + the plant's period in C (lls_plant: setpoints and drive envelope into MuJoCo's affine
            actuators and the casters once per period, the stance switch and claws every substep);
  closed    + the firmware's servo in C each period, the host's planner at the events (the runner).
The bar (issue 28): the closed loop at >= 0.7 of raw mj_step (benchmarks/bench_graph.py measures it
in alternating chunks, fairer on this machine).
"""
from __future__ import annotations

import argparse
import os
import time

import mujoco


def _rtf(robot_time: float, wall: float) -> str:
    return f"{robot_time / wall:7.1f}x real time ({1e6 * wall / (robot_time * 1000):6.1f} us per 1 ms period)"


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--duration", type=float, default=10.0, help="robot time per layer [s]")
    ap.add_argument("--smoke", action="store_true", help="a short run: the script runs and prints its figures (the suite runs it; the figures mean nothing)")
    args = ap.parse_args()
    if args.smoke:
        args.duration = 0.3
    try:
        os.sched_setaffinity(0, {min(os.sched_getaffinity(0))})     # one core
    except (AttributeError, OSError):
        pass
    from lls_sim.mujoco_model.robot_sim import RobotSim
    from lls_sim.mujoco_model.runner import RunConfig, run
    from lls_sim.mujoco_model.gaits import gait_for_speed
    from lls_sim.mujoco_model.robot_sim import InitialState

    gait, _ = gait_for_speed(1.0)
    n = int(args.duration * 1000)

    sim = RobotSim()
    sim.reset(state=InitialState.from_gait(gait))
    substeps = sim.substeps
    t0 = time.perf_counter()
    mujoco.mj_step(sim.model, sim.data, nstep=n * substeps)
    print(f"physics  (mj_step x{substeps}/period):  {_rtf(args.duration, time.perf_counter() - t0)}")
    from lls_sim.mujoco_model.robot_params import RobotDesign

    coarse = RobotDesign().replace(numerics={"physics_dt": 0.001})
    one = RobotSim(coarse)
    one.reset(state=InitialState.from_gait(gait))
    t0 = time.perf_counter()
    mujoco.mj_step(one.model, one.data, nstep=n)
    print(f"physics  (mj_step x1, 1 ms step):   {_rtf(args.duration, time.perf_counter() - t0)}")

    sim.reset(state=InitialState.from_gait(gait))
    t0 = time.perf_counter()
    sim.step(n)
    print(f"RobotSim (impedance, limits, pins): {_rtf(args.duration, time.perf_counter() - t0)}")

    result = run(RunConfig(speed=1.0, duration=args.duration, record=False))
    print(f"closed loop (controllers at 1 kHz): {_rtf(args.duration, result.wall_time)}"
          f"  [{len(result.events) // 4} strides, {'FAILED ' + result.failure if result.failed else 'ok'}]")
    result = run(RunConfig(speed=1.0, duration=args.duration, record=False), design=coarse)
    print(f"closed loop, 1 ms physics step:      {_rtf(args.duration, result.wall_time)}"
          f"  [{len(result.events) // 4} strides, {'FAILED ' + result.failure if result.failed else 'ok'}]")
    print(f"bar: the closed loop at >= 0.7 of raw mj_step (benchmarks/bench_graph.py); load average now "
          f"{os.getloadavg()[0]:.1f} on {os.cpu_count()} cores")


if __name__ == "__main__":
    main()
