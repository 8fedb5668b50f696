"""``lls_analysis``: command-line entry point of the rigid-body LLS analysis.

    lls_analysis scale   [--mass M]                  Table I by dynamic scaling
    lls_analysis gait    [--beta B --delta D] [--sweep-conventions]
    lls_analysis surface [--n N] [--c1 --c2] [--out DIR]   Fig. 6 + stable fractions
    lls_analysis cop     [--n N] [--out DIR]         Fig. 4
    lls_analysis stride  [--beta B --delta D] [--out DIR]  Fig. 7
    lls_analysis table   [--csv PATH] [--n N]        speed -> gait table for the controllers
    lls_analysis gains   [--n N] [--grid G] [--out DIR]    search of (c1, c2)
    lls_analysis incline [--beta B --delta D] [--min-deg A --max-deg A] [--out DIR]   gaits on a slope
    lls_analysis climb-design [--incline A --crank-length L --delta D] [--out DIR]   the 10 deg climb's design
    lls_analysis speed-step [--steps V V ...] [--stances N] [--out DIR]   the fewest stances of a speed step
    lls_analysis brake-table [--csv PATH]         the planned brakes of lls_control.brake_plan
    lls_analysis traverse | steer | turn          across the fall line, the hold's settings, steady turns

Every subcommand prints a human-readable result, or JSON with ``--json``. This module is the parser
only: each subcommand calls one function of :mod:`.paper_reports`, :mod:`.slope_reports` or
:mod:`.planning_reports` with the options that function names, and prints the :class:`.Report` it returns.
"""
from __future__ import annotations

import argparse
import inspect
import json
import sys
from typing import Optional, Sequence

import numpy as np

from lls_description.leg_geometry import LegGeometry

from . import paper_reports, planning_reports, slope_reports
from .gait_table_builder import TABLE_BETA_RANGE
from .incline import incline_deg_argument
from .report import Report


def _emit(args, report: Report) -> None:
    if args.json:
        print(json.dumps(report.data, indent=2, default=_json_default))
    else:
        print(report.text)


def _json_default(o):
    if isinstance(o, np.ndarray):
        return np.where(np.isfinite(o), o, None).tolist() if o.dtype.kind == "f" else o.tolist()
    if isinstance(o, (np.floating, np.integer)):
        return o.item()
    if isinstance(o, complex):
        return [o.real, o.imag]
    return str(o)


def _positive_float(text: str) -> float:
    x = float(text)
    if not (np.isfinite(x) and x > 0.0):
        raise argparse.ArgumentTypeError(f"must be a number > 0, got {text!r}")
    return x


def _stance_count(text: str) -> int:
    n = int(text)
    if n < 1:
        raise argparse.ArgumentTypeError(f"must be a whole number of stances >= 1, got {text!r}")
    return n


def _grid_size(text: str) -> int:
    n = int(text)
    if n < 2:
        raise argparse.ArgumentTypeError(f"grid size must be >= 2, got {n}")
    return n



# ------------------------------------------------------------------ parser
def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="lls_analysis", description="Rigid-body LLS model: gaits, stability, figures.")
    common = argparse.ArgumentParser(add_help=False)
    common.add_argument("--json", action="store_true", help="print machine-readable JSON")
    common.add_argument("--out", dest="out_dir", default=None, help="directory for PNG figures")
    common.add_argument("--quiet", action="store_true", help="no progress on stderr")
    common.add_argument("--workers", type=int, default=None, help="processes for sweeps (default: min(2, CPUs))")
    common.add_argument("--scheduler", default=None, metavar="tcp://HOST:PORT",
                        help="run the sweep's rows on this Dask distributed scheduler instead of local processes")
    sub = p.add_subparsers(dest="command", required=True)

    s = sub.add_parser("scale", parents=[common], help="Table I by dynamic scaling")
    s.add_argument("--mass", type=float, default=1.5)
    s.set_defaults(report=paper_reports.scale)

    for name, report, hlp in (("gait", paper_reports.gait, "one periodic gait"), ("stride", paper_reports.stride, "Fig. 7 stride")):
        s = sub.add_parser(name, parents=[common], help=hlp)
        s.add_argument("--beta", type=float, default=1.04)
        s.add_argument("--delta", type=float, default=0.16)
        s.add_argument("--c1", type=float, default=0.18)
        s.add_argument("--c2", type=float, default=-0.02)
        if name == "gait":
            s.add_argument("--sweep-conventions", action="store_true", help="the 32-combination convention sweep")
        s.set_defaults(report=report)

    s = sub.add_parser("surface", parents=[common], help="Fig. 6 gait surface and stable fraction")
    s.add_argument("--n", type=_grid_size, default=15)
    s.add_argument("--c1", type=float, default=0.18)
    s.add_argument("--c2", type=float, default=-0.02)
    s.set_defaults(report=paper_reports.surface)

    s = sub.add_parser("cop", parents=[common], help="Fig. 4 COP map (cockroach scale)")
    s.add_argument("--n", type=_grid_size, default=13)
    s.add_argument("--v", type=float, default=0.5, help="speed [m/s] (0.35 = Froude-scaled Fig. 7 speed)")
    s.add_argument("--beta", type=float, default=1.0)
    s.set_defaults(report=paper_reports.cop)

    s = sub.add_parser("table", parents=[common], help="write the speed -> gait CSV")
    s.add_argument("--csv", default=None, help="output path (default: lls_control/data/gait_table.csv)")
    s.add_argument("--n", type=_grid_size, default=61)
    s.add_argument("--beta-min", type=float, default=TABLE_BETA_RANGE[0],
                   help="smallest beta_des^TD [rad] (the fastest gait)")
    s.add_argument("--beta-max", type=float, default=TABLE_BETA_RANGE[1],
                   help="largest beta_des^TD [rad] (the slowest gait)")
    s.add_argument("--incline", type=incline_deg_argument, default=None,
                   help="the gaits on a plane tilted by this [deg] in [-90, 90] (docs/slopes.md; needs --csv)")
    s.add_argument("--heading", type=float, default=0.0,
                   help="with --incline: the running direction from the uphill fall line [deg] (0 or 180)")
    s.set_defaults(report=planning_reports.table)

    s = sub.add_parser("gains", parents=[common], help="search (c1, c2) for the most stable surface")
    s.add_argument("--n", type=_grid_size, default=15)
    s.add_argument("--grid", type=_grid_size, default=41)
    s.set_defaults(report=paper_reports.gains)

    s = sub.add_parser("incline", parents=[common], help="periodic gaits up and down an incline")
    s.add_argument("--beta", type=float, default=1.04, help="beta_des^TD [rad]")
    s.add_argument("--delta", type=float, default=0.16, help="heading at touch-down [rad]")
    s.add_argument("--min-deg", type=float, default=-3.0, help="steepest downhill incline [deg]")
    s.add_argument("--max-deg", type=float, default=6.0, help="steepest uphill incline [deg]")
    s.add_argument("--step-deg", type=_positive_float, default=0.25, help="incline step [deg]")
    s.add_argument("--c1", type=float, default=0.18)
    s.add_argument("--c2", type=float, default=-0.02)
    s.add_argument("--crank-length", type=_positive_float, default=None, metavar="L_DEV",
                   help="eq. (1)'s crank length [m] (default: Section IV-A's 0.015)")
    s.add_argument("--claw-release", type=float, default=None, metavar="BETA_LO",
                   help="also the clawed foot (holds tension) released at this lift-off angle [rad]")
    s.set_defaults(report=slope_reports.incline)

    s = sub.add_parser("traverse", parents=[common], help="periodic strides across the fall line of an incline")
    s.add_argument("--speed", type=float, default=1.0254638425877936,
                   help="the level gait's speed [m/s] (the gait table's; default: the Fig. 7 gait)")
    s.add_argument("--heading", type=float, default=90.0,
                   help="running direction from the uphill fall line [deg] (90: uphill on the right)")
    s.add_argument("--max-deg", type=float, default=20.0, help="steepest incline [deg]")
    s.add_argument("--step-deg", type=_positive_float, default=0.5, help="incline step [deg]")
    s.set_defaults(report=slope_reports.traverse)

    s = sub.add_parser("climb-design", parents=[common],
                       help="a longer crank and a stride-level state feedback up a steep slope (docs/slopes.md)")
    s.add_argument("--incline", type=incline_deg_argument, default=10.0, help="uphill incline [deg]")
    s.add_argument("--crank-length", type=_positive_float,
                   default=LegGeometry.of_robot(variant="climbing").crank_length,
                   help="eq. (1)'s l_dev [m] (default: the robot's climbing design, lls_description)")
    s.add_argument("--beta", type=float, default=1.04, help="beta_des^TD [rad]")
    s.add_argument("--delta", type=float, default=0.4, help="heading at touch-down [rad]")
    s.add_argument("--kick", type=float, default=0.02, help="start off the gait by this in v [m/s] and delta [rad]")
    s.add_argument("--strides", type=int, default=60, help="strides to run (two stances each)")
    s.set_defaults(report=slope_reports.climb_design)
    s = sub.add_parser("speed-step", parents=[common],
                       help="the fewest stances of a speed step in the rigid-body model (docs/speed_range.md)")
    s.add_argument("--steps", type=float, nargs="+", metavar="V",
                   default=[0.9, 0.6, 1.0, 0.7, 1.2, 0.9, 0.6, 0.9, 1.4, 1.1], help="pairs of speeds: from to ... [m/s]")
    s.add_argument("--stances", type=_stance_count, default=None,
                   help="plan this many stances (default: the fewest that reach the target gait)")
    s.add_argument("--hold", type=_stance_count, default=20, help="stances on the target's inputs after the plan")
    s.set_defaults(report=planning_reports.speed_step)
    s = sub.add_parser("brake-table", parents=[common],
                       help="the 3-stance brake plans the gait planner starts a step down with (lls_control.brake_plan)")
    s.add_argument("--csv", default=None, help="output CSV (default: lls_control/data/brake_plans.csv)")
    s.add_argument("--gait-table", default=None,
                   help="the planner's gait table CSV the plans are for (default: the packaged, level one)")
    s.add_argument("--min-start", type=_positive_float, default=0.8, help="slowest start (gait-table) speed [m/s]")
    s.add_argument("--max-start", type=_positive_float, default=1.6, help="fastest start speed [m/s]")
    s.add_argument("--max-drop", type=_positive_float, default=0.2, help="largest drop of the table speed [m/s]")
    s.add_argument("--step", type=_positive_float, default=0.025, help="grid step of start and drop [m/s]")
    s.set_defaults(report=planning_reports.brake_table)
    s = sub.add_parser("steer", parents=[common],
                       help="the heading hold's feed-forward across the fall line, for a commanded speed")
    s.add_argument("--incline", type=incline_deg_argument, required=True, help="incline [deg] in [-90, 90]")
    s.add_argument("--heading", type=float, required=True,
                   help="running direction from the uphill fall line [deg] (90: uphill on the right)")
    s.add_argument("--speed", type=float, default=1.0, help="commanded robot speed [m/s]")
    s.set_defaults(report=slope_reports.steer)
    s = sub.add_parser("turn", parents=[common], help="steady turns per speed (figure) and the planner's turning "
                       "feed-forward (--table)")
    s.add_argument("--speeds", type=_positive_float, nargs="+", default=[0.6, 0.8, 1.0, 1.2, 1.4],
                   help="gait-table speeds [m/s]")
    s.add_argument("--max-yaw-rate", type=_positive_float, default=3.0, help="continue the turns up to [rad/s]")
    s.add_argument("--table", dest="table_csv", default=None, metavar="CSV",
                   help="write the feed-forward slopes (lls_control/data/turning_gains.csv)")
    s.set_defaults(report=planning_reports.turn)
    return p


def run_report(args) -> Report:
    """Call the subcommand's library function with the options it names (progress on stderr unless --quiet)."""
    options = dict(vars(args), progress=None if args.quiet else sys.stderr)
    return args.report(**{name: options[name] for name in inspect.signature(args.report).parameters})


def main(argv: Optional[Sequence[str]] = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        _emit(args, run_report(args))
        return 0
    except ValueError as exc:
        print(f"lls_analysis: error: {exc}", file=sys.stderr)
        return 2
    except BrokenPipeError:  # output piped into `head` etc.
        sys.stdout = None
        return 0


if __name__ == "__main__":
    sys.exit(main())
