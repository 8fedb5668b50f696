"""``lls_sim_run``'s sweeps: speeds, steps, turn-range, climb, identify-climb, basin, friction, stance-turn.

Each is a call into its library (``lls_sim.mujoco_model``, ``lls_sim.basin``) and the lines it prints;
the parser is in :mod:`lls_sim.cli.sim_run`.
"""
from __future__ import annotations

import math
import sys
from pathlib import Path

from lls_description.motors import load_motors
from lls_sim.mujoco_model.robot_params import load_design


def cmd_friction(args) -> int:
    from lls_sim.mujoco_model.friction_sweep import friction_sweep, write_friction_csv
    from lls_sim.mujoco_model.plots import friction_figure

    design, motors = load_design(args.robot), load_motors(args.motors)
    rows = friction_sweep(args.mu, args.duration, args.speed, design, motors)
    out = Path(args.out)
    write_friction_csv(out / "caster_friction.csv", rows)
    friction_figure(rows, out / "caster_friction.png")
    for r in rows:
        print(f"mu = {r[0]:.4f}: mean speed {r[1]:.3f} m/s, stance {r[2]:.4f} s, {r[3]} strides"
              + (" FAILED (gait lost)" if r[4] else ""))
    return 0


def cmd_speeds(args) -> int:
    from lls_sim.mujoco_model.plots import speed_range_figure
    from lls_sim.mujoco_model.speed_sweep import speed_sweep, summary_lines

    out = Path(args.out)
    rows = speed_sweep(args.speeds, args.gains, args.duration, out, args.workers, args.scheduler, sys.stderr,
                       args.seed)
    for r in sorted(rows, key=lambda r: (r.gains, r.commanded)):
        state = f"FELL at {r.t_end:.1f} s ({r.failure})" if r.failed else f"{r.t_end:.0f} s, no fall"
        print(f"{r.gains:5s} {r.commanded:.2f} m/s: mean {r.mean_speed:.3f} m/s ({100 * r.error:+.2f} %), "
              f"{r.strides} strides, {state}, loop ratio {r.loop_ratio:.3f}")
    for line in summary_lines(rows):
        print(line)
    path = speed_range_figure(rows, out / "speed_range.png")
    print(f"wrote {out / 'speed_range.csv'} and {path}")
    if args.write_feedforward:
        from lls_sim.mujoco_model.speed_sweep import write_learnt_feedforward

        write_learnt_feedforward(args.write_feedforward, rows, args.duration, args.speeds)
        print(f"wrote {args.write_feedforward}")
    return 0


def cmd_turn_range(args) -> int:
    from lls_sim.mujoco_model.turn_range import largest_tracked, rigid_tightest, turn_range_figure, turn_sweep, write_limits

    out = Path(args.out)
    rows = turn_sweep(args.speeds, args.yaw_rates, out, args.duration, args.workers, args.scheduler, sys.stderr)
    rigid = {v: (left, right) for v, left, right in rigid_tightest(sorted(set(args.speeds)))}
    for v in sorted(rigid):
        left, right = largest_tracked(rows, v, 1.0), largest_tracked(rows, v, -1.0)
        print(f"{v:.2f} m/s: the robot tracks up to +{left:g} / -{right:g} rad/s; the rigid-body model turns up "
              f"to +{rigid[v][0]:.2f} / -{rigid[v][1]:.2f} rad/s")
    path = turn_range_figure(rows, [(v, *rigid[v]) for v in sorted(rigid)], out / "turn_range.png")
    if args.write_limits:
        write_limits(args.write_limits, rows)
        print(f"wrote {args.write_limits}")
    print(f"wrote {out / 'turn_range.csv'} and {path}")
    return 0


def cmd_climb(args) -> int:
    from lls_sim.mujoco_model.climb import climb_sweep, summary_lines
    from lls_sim.mujoco_model.plots import climb_figure

    out = Path(args.out)
    rows = climb_sweep(args.inclines, args.speed, args.duration, out, args.workers, args.scheduler, sys.stderr,
                       args.seed, args.heading, args.design, args.grip_force)
    for r in rows:
        print(r.line())
    for line in summary_lines(rows):
        print(line)
    path = climb_figure(rows, load_motors(args.motors), out / "climb.png")
    print(f"wrote {out / 'climb.csv'} and {path}")
    return 0


def cmd_identify_climb(args) -> int:
    from lls_control.climb_feedback import FILE_NAME, write_feedbacks

    from lls_sim.rigid_body.planning_reports import packaged_data_path
    from lls_sim.mujoco_model.climb_identification import ClimbDesign, identify

    climb, design = ClimbDesign(), load_design(args.robot)
    out = Path(args.out) if args.out else packaged_data_path(FILE_NAME)
    feedbacks = []
    for deg in args.inclines:
        fb = identify(math.radians(deg), design, climb, progress=lambda text: print(f"{deg:g} deg: {text}",
                                                                                    file=sys.stderr))
        n = fb.notes
        print(f"{deg:g} deg: robot's gait {fb.x_star[0]:.3f} m/s at touch-down (rigid-body {n['rigid_body_speed']:.3f}); "
              f"max |eig| open loop {n['open_loop_max_abs_eig']:.3f}, with the feedback "
              f"{n['closed_loop_max_abs_eig']:.3f}; observer rms {[round(v, 4) for v in n['observer_rms']]}")
        feedbacks.append(fb)
    write_feedbacks(out, feedbacks)
    print(f"wrote {out}")
    return 0


def cmd_steps(args) -> int:
    from lls_sim.mujoco_model.plots import speed_steps_figure
    from lls_sim.mujoco_model.speed_steps import step_sweep, summary_lines

    if len(args.steps) % 2:
        print(f"lls_sim_run steps: --steps takes pairs of speeds (from to), got {len(args.steps)} values",
              file=sys.stderr)
        return 2
    out = Path(args.out)
    steps = [tuple(args.steps[i:i + 2]) for i in range(0, len(args.steps), 2)]
    rows = step_sweep(steps, args.at, args.after, out, args.workers, args.scheduler, sys.stderr, args.seed)
    for line in summary_lines(rows):
        print(line)
    path = speed_steps_figure(rows, out / "speed_steps.png")
    print(f"wrote {out / 'speed_steps.csv'} and {path}")
    return 0


def cmd_basin(args) -> int:
    import time

    from lls_sim.basin.figures import basin_figure
    from lls_sim.basin.monte_carlo import monte_carlo, table_lines

    out = Path(args.out)
    start = time.perf_counter()
    rows = monte_carlo(args.speeds, args.trials, out, args.workers, args.scheduler, sys.stderr, args.seed)
    elapsed = time.perf_counter() - start
    lines = table_lines(rows)
    (out / "basin_95.md").write_text("\n".join(lines) + "\n")
    path = basin_figure(rows, out / "basin.png")
    for v in sorted({r.speed for r in rows}):
        mine = [r for r in rows if r.speed == v]
        print(f"{v:g} m/s: {len(mine)} trials, recovered {sum(r.mujoco for r in mine)} (MuJoCo), "
              f"{sum(r.rigid for r in mine)} (rigid body)")
    print("largest perturbation recovered 95 % of the time:")
    print("\n".join(lines))
    print(f"{len(rows)} trials in this output; this call took {elapsed:.0f} s; wrote {out / 'basin.csv'}, "
          f"{out / 'basin_95.md'}, {path}")
    return 0


def cmd_stance_turn(args) -> int:
    from lls_control.leg_odometry import write_stance_turn
    from lls_sim.mujoco_model.stance_turn import measure_stance_turn

    points = measure_stance_turn(args.speeds, args.duration, args.stances)
    for beta, turn in points:
        print(f"beta_td {beta:.3f} rad: {turn:.4f} rad of yaw per stance")
    if args.write:
        command = (f"ros2 run lls_sim lls_sim_run stance-turn --speeds {' '.join(f'{v:g}' for v in args.speeds)} "
                   f"--duration {args.duration:g} --stances {args.stances} --write FILE")
        write_stance_turn(args.write, points, "The MuJoCo robot's turn per stance [rad] (magnitude; a left stance "
                          "turns left) against its touch-down\nangle beta^TD [rad], from its gyro in straight "
                          "runs: the leg odometry's turn when the events carry\nno gyro yaw "
                          "(docs/odometry.md). Written by:\n  " + command)
        print(f"wrote {args.write}")
    return 0
