"""What the host's planner is given from the rigid-body model: the gait table, speed steps, brake plans, turns.

Library functions behind ``lls_analysis``'s subcommands (``lls_sim.rigid_body.cli``): each takes the
subcommand's options as keyword arguments (SI units, radians, inclines in degrees as on the command
line) and returns a :class:`Report`, the JSON data and the text the command prints.
"""
from __future__ import annotations

import time
from dataclasses import asdict
from pathlib import Path

import numpy as np

from .report import Report


def packaged_data_path(name: str) -> Path:
    """Where ``lls_control/data/<name>`` lives in the source tree (the tables this CLI writes)."""
    import lls_control

    return Path(lls_control.__file__).resolve().parent / "data" / name


def table(*, beta_min, beta_max, n, incline, csv, heading) -> Report:
    """Write the speed -> gait table (lls_control/data/gait_table.csv) the planner runs on."""
    from lls_control.gait_table import write_gait_csv

    from .gait_table_builder import TABLE_DELTA, build_gait_points
    from .return_map import ReturnMap

    betas = np.linspace(beta_min, beta_max, n)
    if incline is None:
        pts, _ = build_gait_points(ReturnMap(), betas)
        where = ""
    else:
        from .gait_table_builder import incline_gait_points
        from .incline import Incline

        if not csv:
            raise ValueError("--incline needs --csv PATH (the packaged table is the level one)")
        pts = incline_gait_points(Incline(np.radians(incline), np.radians(heading)), betas)
        where = f" on a {incline:g} deg incline (heading {heading:g} deg from uphill)"
    path = Path(csv) if csv else packaged_data_path("gait_table.csv")
    write_gait_csv(path, pts)
    lines = [f"gait table at delta = {TABLE_DELTA} rad{where}, {len(pts)} gaits, written to {path}",
             "  speed  beta_td  beta_lo   omega  T_step  max_eig"]
    lines += [f"  {p.speed:.3f}  {p.beta_des_td:.4f}  {p.beta_des_lo:.4f}  {p.omega:6.3f}  {p.step_period:.4f}  {p.max_eig:.3f}" for p in pts]
    return Report({"path": str(path), "points": [asdict(p) for p in pts]}, "\n".join(lines))


def speed_step(*, steps, stances, hold, out_dir) -> Report:
    """The fewest stances of each speed step (docs/speed_range.md)."""
    from lls_control.gait_table import GaitTable

    from .figures import plot_speed_step_plans
    from .return_map import ReturnMap
    from .speed_step_plan import fewest_stances, held_speeds, plan_speed_step

    if len(steps) % 2:
        raise ValueError(f"--steps takes pairs of speeds (from to ...), got {len(steps)} numbers")
    rm, table = ReturnMap(), GaitTable.default()
    plans, rows, lines = [], [], ["speed steps through the rigid-body return map (the shipped gait table's gaits):"]
    for v_from, v_to in zip(steps[::2], steps[1::2]):
        plan = (plan_speed_step(rm, table, v_from, v_to, stances) if stances
                else fewest_stances(rm, table, v_from, v_to))
        held = held_speeds(rm, plan, hold)
        plans.append(plan)
        rows.append(dict(plan.as_dict(), held_speed_range=[float(held.min()), float(held.max())]))
        lines.append(f"  {v_from:g} -> {v_to:g} m/s: {plan.stances} stances, "
                     + ("on the target gait" if plan.reached else "target NOT reached")
                     + f" (|error| {np.abs(plan.terminal_error).max():.3f} of the tolerance's units), then "
                     f"{hold} stances on its inputs at {held.min():.4f}-{held.max():.4f} m/s; "
                     f"delta up to {plan.states[:, 1].max():.3f} rad")
        lines += [f"    stance {k}: v {x[0]:.3f} m/s, delta {x[1]:+.3f} rad -> beta^TD {b:.3f} rad, "
                  f"omega {o:.2f} rad/s" for k, (x, b, o) in enumerate(zip(plan.states, plan.beta_td, plan.omega))]
    out = []
    if out_dir:
        out.append(str(plot_speed_step_plans(plans, Path(out_dir) / "speed_step_plans.png",
                                             "Speed steps in the rigid-body model: the inputs of each stance")))
        lines.append("wrote " + ", ".join(out))
    return Report({"plans": rows, "figures": out}, "\n".join(lines))


def brake_table(*, min_start, max_start, step, max_drop, gait_table, csv) -> Report:
    """Write the 3-stance brake plans the gait planner starts a step down with."""
    from lls_control.brake_plan import write_brake_csv
    from lls_control.gait_table import GaitTable

    from .return_map import ReturnMap
    from .speed_step_plan import brake_plans

    starts = np.round(np.arange(min_start, max_start + 1e-9, step), 6)
    drops = np.round(np.arange(step, max_drop + 1e-9, step), 6)
    t0 = time.perf_counter()
    table = GaitTable.from_csv(gait_table) if gait_table else GaitTable.default()
    plans = brake_plans(ReturnMap(), table, starts, drops)
    path = Path(csv) if csv else packaged_data_path("brake_plans.csv")
    write_brake_csv(path, plans)
    return Report({"csv": str(path), "plans": len(plans), "starts": starts.tolist(), "drops": drops.tolist()},
                  f"wrote {len(plans)} brake plans ({len(starts)} start speeds {starts[0]:g}-{starts[-1]:g} m/s x "
                  f"{len(drops)} drops {drops[0]:g}-{drops[-1]:g} m/s) to {path} in {time.perf_counter() - t0:.0f} s")


def turn(*, speeds, max_yaw_rate, table_csv, out_dir) -> Report:
    """The steady turns per speed (figure), and the planner's turning feed-forward (``table_csv``)."""
    from lls_control.gait_table import GaitTable
    from lls_control.turning_feedforward import write_turning_csv

    from .traverse import traverse_map
    from .turning import straight_guess, turning_branch, turning_eigenvalues, turning_gain_rows

    rm, table = traverse_map(), GaitTable.default()
    branches, ends = {}, {}
    for v in speeds:
        g = table.lookup(v)
        both = [turning_branch(rm, g.beta_des_td, g.speed, s * 0.01, max_yaw=max_yaw_rate * 2 * g.step_period,
                               straight=straight_guess(g)) for s in (1.0, -1.0)]
        branches[v] = list(reversed(both[1].gaits[1:])) + list(both[0].gaits)
        half = min(both[0].gaits, key=lambda t: abs(t.yaw_rate - 0.5))      # the turn nearest 0.5 rad/s
        lam = np.abs(turning_eigenvalues(rm, half)[0])
        ends[v] = {"left": both[0].tightest.yaw_rate, "right": both[1].tightest.yaw_rate,
                   "why": [b.end_reason for b in both], "turn": {"yaw_rate": half.yaw_rate, "steer": half.steer,
                                                                "omega": half.omega, "eigenvalues": sorted(lam)}}
    text = "\n".join(f"{v:.2f} m/s: steady turns up to {e['left']:+.3f} / {e['right']:+.3f} rad/s ({e['why'][0]}); at "
                     f"{e['turn']['yaw_rate']:+.3f} rad/s steer {e['turn']['steer']:+.4f} rad, omega "
                     f"{e['turn']['omega']:.3f} rad/s, |eigenvalues| "
                     + ", ".join(f"{x:.3f}" for x in e['turn']['eigenvalues']) for v, e in ends.items())
    if table_csv:
        rows, skipped = turning_gain_rows(rm, table.points)
        write_turning_csv(table_csv, rows, "d steer / d yaw rate [rad per rad/s] of the rigid-body model's steady "
                          "turns about each gait of\ngait_table.csv (lls_sim.rigid_body.turning). Written by: "
                          "ros2 run lls_sim lls_analysis turn --table FILE")
        text += f"\nwrote {table_csv} ({len(rows)} speeds; none next to the straight gait at {skipped} m/s)"
    if out_dir:
        from .figures import turning_figure

        text += f"\nwrote {turning_figure(branches, Path(out_dir) / 'turning.png')}"
    return Report({"ends": ends}, text)
