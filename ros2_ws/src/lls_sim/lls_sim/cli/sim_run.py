"""``lls_sim_run`` (``ros2 run lls_sim lls_sim_run``, or ``python -m lls_sim.cli.sim_run``): the parser, and the run.

The sweeps' commands are in :mod:`lls_sim.cli.sweeps`.

Subcommands::

    run       the standalone closed loop; writes steps.csv, fig8/9/10 .png, verdict.txt, a video
              e.g.  lls_sim_run run --speed 1.0 --duration 20 --plot out/ --video out/run.mp4
                    lls_sim_run run --duration 12 --gif docs/figures/mujoco_run.gif   (the README's GIF)
    speeds    the speed range: mean speed against command, both gain sets (figure + CSV, resumable)
              e.g.  lls_sim_run speeds --out out/speeds            (9 speeds x 2 gain sets x 60 s: ~2 min)
    steps     speed steps of +-0.3 m/s: strides to settle within 2 % of the new command (figure + CSV, resumable)
              e.g.  lls_sim_run steps --out out/steps              (8 steps x 22 s: ~15 s)
    basin     the Monte Carlo of the basin of stability, MuJoCo robot and rigid-body model (CSV + PNG + table)
              e.g.  lls_sim_run basin --trials 210 --out out/basin     (5 speeds x 210 trials: ~5 min)
    identify-climb
              the climb's stride feedback, identified on the robot per incline (JSON; the package's by default)
              e.g.  lls_sim_run identify-climb --inclines 5 10     (~4 s per incline; default: 2.5-14 deg)
    friction  the caster-friction sweep (figure + CSV)
    mjcf      print the generated MJCF of the design
"""
from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path
from typing import Optional, Sequence

from lls_sim.cli import sweeps
from lls_sim.mujoco_model.metrics import step_metrics
from lls_description.motors import load_motors
from lls_sim.mujoco_model.robot_params import load_design
from lls_sim.mujoco_model.run_outputs import summary_lines, write_figures
from lls_sim.mujoco_model.runner import PushSpec, RunConfig, run
from lls_sim.mujoco_model.speed_steps import DEFAULT_STEPS
from lls_sim.rigid_body.incline import incline_deg_argument


def _design(args):
    design = load_design(args.robot)
    if args.friction is not None:
        design = design.replace(casters={"friction_coefficient": args.friction})
    incline, heading = getattr(args, "incline", None), getattr(args, "heading", None)
    if incline is not None or heading is not None:
        terrain = {}
        if incline is not None:
            terrain["incline"] = math.radians(incline)
        if heading is not None:
            terrain["heading"] = math.radians(heading)
        design = design.replace(terrain=terrain)
    return design


def _grip_force(text: str) -> float:
    x = float(text)
    if not x > 0.0:                       # NaN fails too
        raise argparse.ArgumentTypeError(f"must be a force > 0 N (inf: never slips), got {text!r}")
    return x


def _finite_deg(text: str) -> float:
    x = float(text)
    if not math.isfinite(x):
        raise argparse.ArgumentTypeError(f"must be a finite angle [deg], got {text!r}")
    return x


def speed_for_beta_des(beta_des: float) -> float:
    """The speed command whose gait (the table at command x the loop's feed-forward) has beta_des^TD."""
    from lls_control.gait_table import GaitTable
    from lls_control.speed_regulator import SpeedLoopParams

    return SpeedLoopParams().robot_speed(GaitTable.default().speed_at_beta(beta_des))


def cmd_run(args) -> int:
    design, motors = _design(args), load_motors(args.motors)
    if args.beta_des is not None:
        args.speed = speed_for_beta_des(args.beta_des)
        print(f"beta_des^TD = {args.beta_des:g} rad: commanded speed {args.speed:.3f} m/s")
    push = PushSpec(args.push_time, args.push_impulse) if args.push_impulse else None
    if args.gif and not 0 <= args.gif_start < args.duration:
        print(f"lls_sim_run: error: --gif-start {args.gif_start} s is outside the run (--duration {args.duration} s)",
              file=sys.stderr)
        return 2
    config = RunConfig(speed=args.speed, duration=args.duration, seed=args.seed, push=push,
                       video_fps=args.fps if (args.video or args.gif) else 0, yaw_rate=args.yaw_rate)
    if not design.terrain.level:
        print(f"terrain: incline {math.degrees(design.terrain.incline):+.2f} deg, heading "
              f"{math.degrees(design.terrain.heading):.1f} deg from the uphill fall line")
    try:
        result = run(config, design, motors)
    except ValueError as exc:
        print(f"lls_sim_run: error: {exc}", file=sys.stderr)
        return 2
    steps = step_metrics(result)
    print("\n".join(summary_lines(config, result, steps)))
    if args.plot:
        verdict = write_figures(Path(args.plot), result, design, motors, steps, push)
        if verdict is not None:
            print(verdict)
        print(f"wrote {args.plot}/steps.csv and figures")
    if args.video and result.frames is not None:
        from lls_sim.mujoco_model.video import render_video

        path = render_video(design, motors, result.frames, args.video, fps=args.fps)
        print(f"wrote {path}")
    if args.gif and result.frames is not None:
        from lls_sim.mujoco_model.video import render_gif

        path = render_gif(design, motors, result.frames, args.fps, args.gif, start=args.gif_start,
                          seconds=args.gif_seconds, fps=args.gif_fps, width=args.gif_width,
                          height=args.gif_width * 3 // 4)
        print(f"wrote {path} ({path.stat().st_size / 1e6:.2f} MB)")
    return 1 if result.failed else 0


def cmd_mjcf(args) -> int:
    from lls_sim.mujoco_model.mjcf_builder import build_mjcf

    sys.stdout.write(build_mjcf(load_design(args.robot), load_motors(args.motors)))
    return 0


def _positive(text: str) -> float:
    value = float(text)
    if not value > 0:
        raise argparse.ArgumentTypeError(f"must be > 0, got {text}")
    return value


def _sweep_arguments(parser, out: str, what: str) -> None:
    """--seed, --workers, --scheduler and --out of a sweep (lls_sim.sweep)."""
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--workers", type=int, default=None, help="local processes (default: min(2, CPUs))")
    parser.add_argument("--scheduler", default=None, metavar="tcp://HOST:PORT",
                        help="run on this Dask distributed scheduler instead of local processes")
    parser.add_argument("--out", default=out, help=f"directory of {what}")


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="lls_sim_run", description="Distributed-mass MuJoCo LLS runner, standalone.")
    p.add_argument("--robot", default=None, help="robot design YAML (default: lls_description/robot.yaml)")
    p.add_argument("--motors", default=None, help="motors YAML (default: lls_description/motors.yaml)")
    sub = p.add_subparsers(dest="command", required=True)
    r = sub.add_parser("run", help="closed-loop run with metrics, figures, verdict, video")
    r.add_argument("--speed", type=float, default=1.0, help="desired speed [m/s] (gait-table lookup)")
    r.add_argument("--beta-des", type=float, default=None,
                   help="run at the speed command whose gait has this beta_des^TD [rad] (instead of --speed)")
    r.add_argument("--yaw-rate", type=float, default=0.0,
                   help="commanded yaw rate [rad/s], + counter-clockwise (a left turn), REP-103")
    r.add_argument("--duration", type=float, default=20.0, help="robot time [s]")
    r.add_argument("--plot", default=None, help="output directory for steps.csv, figures, verdict")
    r.add_argument("--video", default=None, help="video file (.mp4 or .gif)")
    r.add_argument("--fps", type=int, default=30, help="video frame rate (also the rate frames are stored at)")
    r.add_argument("--gif", default=None, help="a small looping GIF of part of the run (e.g. for the README)")
    r.add_argument("--gif-start", type=float, default=6.0, help="robot time the GIF starts at [s]")
    r.add_argument("--gif-seconds", type=_positive, default=4.0, help="robot time the GIF shows [s]")
    r.add_argument("--gif-fps", type=_positive, default=10.0, help="GIF frame rate (every k-th stored frame)")
    r.add_argument("--gif-width", type=lambda t: int(_positive(t)), default=480, help="GIF width [px] (height = 3/4 of it)")
    r.add_argument("--seed", type=int, default=0)
    r.add_argument("--friction", type=float, default=None, help="caster friction coefficient override")
    r.add_argument("--incline", type=incline_deg_argument, default=None,
                   help="tilt of the running plane [deg] in [-90, 90] (docs/slopes.md; default: lls_description/robot.yaml)")
    r.add_argument("--heading", type=_finite_deg, default=None,
                   help="the robot's start from the uphill fall line [deg] (0 uphill, 180 downhill)")
    r.add_argument("--push-time", type=float, default=8.0, help="time of the lateral push [s]")
    r.add_argument("--push-impulse", type=float, default=0.0, help="lateral push [N s] (0: none)")
    r.set_defaults(func=cmd_run)
    s = sub.add_parser("speeds", help="the speed range: mean speed against command (figure + CSV)")
    s.add_argument("--speeds", type=_positive, nargs="+", default=[0.6, 0.7, 0.8, 0.9, 1.0, 1.1, 1.2, 1.3, 1.4])
    s.add_argument("--gains", nargs="+", choices=("robot", "paper"), default=["robot", "paper"],
                   help="robot: the gains scheduled by speed; paper: the fixed (0.18, -0.02)")
    s.add_argument("--duration", type=_positive, default=60.0, help="robot time per run [s]")
    s.add_argument("--write-feedforward", metavar="CSV", default=None,
                   help="write the loop ratios learnt with the robot's gains as the speed loop's feed-forward "
                        "(lls_control/data/speed_feedforward.csv)")
    _sweep_arguments(s, "out/speeds", "speed_range.csv (resumed) and .png")
    s.set_defaults(func=sweeps.cmd_speeds)
    t = sub.add_parser("steps", help="speed steps: strides to settle after a step of the command (figure + CSV)")
    t.add_argument("--steps", type=_positive, nargs="+", default=[v for step in DEFAULT_STEPS for v in step],
                   metavar="V", help="pairs of speeds: from to [from to ...] [m/s]")
    t.add_argument("--at", type=_positive, default=8.0, help="time of the step [s]")
    t.add_argument("--after", type=_positive, default=14.0, help="robot time after the step [s]")
    _sweep_arguments(t, "out/steps", "speed_steps.csv (resumed) and .png")
    t.set_defaults(func=sweeps.cmd_steps)
    u = sub.add_parser("turn-range", help="the largest yaw rate the robot tracks per speed (figure + CSV)")
    u.add_argument("--speeds", type=_positive, nargs="+", default=[0.6, 0.8, 1.0, 1.2, 1.4])
    u.add_argument("--yaw-rates", type=_positive, nargs="+", default=[0.25, 0.5, 0.75, 1.0, 1.25, 1.5, 2.0],
                   help="|yaw rate| grid [rad/s], run both ways")
    u.add_argument("--duration", type=_positive, default=25.0, help="robot time per run [s] (the step at 5 s)")
    u.add_argument("--write-limits", default=None, metavar="CSV",
                   help="write the range as the command's clamp (lls_control/data/turning_limits.csv)")
    _sweep_arguments(u, "out/turn_range", "turn_range.csv (resumed) and .png")
    u.set_defaults(func=sweeps.cmd_turn_range)
    c = sub.add_parser("climb", help="the climb test: runs up the fall line of tilted planes (figure + CSV)")
    c.add_argument("--inclines", type=incline_deg_argument, nargs="+", default=[-2.0, -1.0, 0.0, 1.0, 2.0, 3.0, 4.0, 5.0],
                   help="inclines [deg] in [-90, 90], positive uphill")
    c.add_argument("--speed", type=_positive, default=1.0, help="commanded speed [m/s]")
    c.add_argument("--heading", type=_finite_deg, default=0.0,
                   help="running direction from the uphill fall line [deg] (0 up it, 90 across it: the traverse)")
    c.add_argument("--duration", type=_positive, default=60.0, help="robot time per run [s]")
    c.add_argument("--design", choices=("robot", "climbing"), default="robot",
                   help="lls_description/robot.yaml as it is, or the climbing design (30 mm crank, stance yaw hold, the "
                        "climb's stride feedback; up the fall line, at its gait's speed)")
    c.add_argument("--grip-force", type=_grip_force, default=None,
                   help="the claws' grip [N] for these runs (inf: an unbreakable pin; default: the design's)")
    _sweep_arguments(c, "out/climb", "climb.csv (resumed) and .png")
    c.set_defaults(func=sweeps.cmd_climb)
    i = sub.add_parser("identify-climb", help="the climb's stride feedback per incline, identified on the robot")
    i.add_argument("--inclines", type=incline_deg_argument, nargs="+",
                   default=[2.5, 5.0, 7.5, 10.0, 11.0, 12.0, 13.0, 14.0],
                   help="uphill inclines [deg]")
    i.add_argument("--out", default=None, help="JSON file (default: lls_control/data/climb_feedback.json)")
    i.set_defaults(func=sweeps.cmd_identify_climb)
    b = sub.add_parser("basin", help="Monte Carlo of the basin of stability (CSV + PNG + 95 %% table)")
    b.add_argument("--speeds", type=_positive, nargs="+", default=[0.6, 0.8, 1.0, 1.2, 1.4])
    b.add_argument("--trials", type=int, default=210, help="perturbations per speed (a third of each kind)")
    _sweep_arguments(b, "out/basin", "basin.csv (resumed), basin.png, basin_95.md")
    b.set_defaults(func=sweeps.cmd_basin)
    f = sub.add_parser("friction", help="caster-friction sweep")
    f.add_argument("--mu", type=float, nargs="+", default=[0.0, 0.001, 0.002, 0.005, 0.01])
    f.add_argument("--duration", type=float, default=12.0)
    f.add_argument("--speed", type=float, default=1.0)
    f.add_argument("--out", default="out")
    f.set_defaults(func=sweeps.cmd_friction)
    st = sub.add_parser("stance-turn", help="the robot's turn per stance against beta^TD, from its gyro (the "
                        "odometry's turn without a gyro)")
    st.add_argument("--speeds", type=_positive, nargs="+", default=[1.4, 1.1, 1.0, 0.9, 0.8, 0.7, 0.6])
    st.add_argument("--duration", type=_positive, default=20.0, help="robot time per run [s]")
    st.add_argument("--stances", type=int, default=40, help="the last stances of each run averaged")
    st.add_argument("--write", metavar="CSV", default=None,
                    help="write the table (lls_control/data/stance_turn.csv)")
    st.set_defaults(func=sweeps.cmd_stance_turn)
    m = sub.add_parser("mjcf", help="print the generated MJCF")
    m.set_defaults(func=cmd_mjcf)
    return p


def main(argv: Optional[Sequence[str]] = None) -> int:
    args = build_parser().parse_args(argv)
    return int(args.func(args))


if __name__ == "__main__":
    sys.exit(main())
