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

Every subcommand prints a human-readable result, or JSON with ``--json``.
"""
from __future__ import annotations

import argparse
import json
import math
import sys
import time
from dataclasses import asdict
from pathlib import Path
from typing import Optional, Sequence

import numpy as np

from lls_control.leg_angle_law import LegAngleGains, c3_coefficient

from .gait_table_builder import TABLE_BETA_RANGE
from .incline import incline_deg_argument


def _emit(args, data: dict, text: str) -> None:
    if args.json:
        print(json.dumps(data, indent=2, default=_json_default))
    else:
        print(text)


def _json_default(o):
    if isinstance(o, np.ndarray):
        return np.where(np.isfinite(o), o, None).tolist() if o.dtype.kind == "f" else o.tolist()
    if isinstance(o, (np.floating, np.integer)):
        return o.item()
    if isinstance(o, complex):
        return [o.real, o.imag]
    return str(o)


def _progress(args):
    return None if args.quiet else sys.stderr


# ------------------------------------------------------------------ scale
def cmd_scale(args) -> int:
    from .params import COCKROACH_TABLE_I, ROBOT_TABLE_I
    from .scaling import scale_table_column

    scaled = scale_table_column(COCKROACH_TABLE_I, args.mass)
    rows = [(f, getattr(COCKROACH_TABLE_I, f), getattr(scaled, f), getattr(ROBOT_TABLE_I, f))
            for f in ("mass", "inertia", "leg_length", "stiffness", "stride_frequency")]
    text = "Table I by geometric + Froude scaling\n" + f"{'parameter':18s} {'cockroach':>10s} {'scaled':>12s} {'paper robot':>12s}\n"
    text += "\n".join(f"{n:18s} {a:10.4g} {b:12.5g} {c:12.4g}" for n, a, b, c in rows)
    _emit(args, {"cockroach": asdict(COCKROACH_TABLE_I), "scaled": asdict(scaled), "paper_robot": asdict(ROBOT_TABLE_I)}, text)
    return 0


# ------------------------------------------------------------------ gait
def cmd_gait(args) -> int:
    from .convention_sweep import FIG7, sweep_conventions
    from .periodic_gait import find_periodic_gait
    from .return_map import ReturnMap
    from .stability import gait_eigenvalues

    if args.sweep_conventions:
        rows = sweep_conventions()
        lines = ["phase_td damper  liftoff delta    hip      |      v    theta  theta_dot   omega  T_step  match"]
        data = []
        for r in rows:
            c = r.conventions
            head = f"{c.crank_phase_td:8.4f} {c.damper_on:7s} {c.liftoff_on:7s} {c.delta_frame:8s} {c.hip_side:8s} |"
            if r.gait is None:
                lines.append(head + "  no gait: " + r.error)
                data.append({"conventions": asdict(c), "gait": None, "error": r.error})
                continue
            g = r.gait
            lines.append(head + f" {g.v:6.4f} {g.theta:+8.4f} {g.theta_dot:+9.4f} {g.omega:7.3f} {g.step_period:7.4f}  {'YES' if r.matches else ''}")
            data.append({"conventions": asdict(c), "gait": g.as_dict(), "matches_fig7": r.matches})
        lines.append(f"paper Fig. 7: v={FIG7['v']}, theta={FIG7['theta']}, theta_dot={FIG7['theta_dot']} at beta=1.04, delta=0.16")
        _emit(args, {"rows": data}, "\n".join(lines))
        return 0
    rm = ReturnMap()
    g = find_periodic_gait(rm, args.beta, args.delta)
    gains = LegAngleGains(args.c1, args.c2)
    eig = gait_eigenvalues(rm, g, gains)
    c3 = c3_coefficient(gains, g.beta_td, g.beta_lo)
    text = (f"periodic gait at beta_des={g.beta_td} rad, delta={g.delta} rad (Section IV-A parameters)\n"
            f"  v = {g.v:.5f} m/s   theta = {g.theta:+.5f} rad   theta_dot = {g.theta_dot:+.5f} rad/s\n"
            f"  beta_des^LO = {g.beta_lo:.5f} rad   omega = {g.omega:.4f} rad/s   step period = {g.step_period:.5f} s"
            f"   stride frequency = {g.stride_frequency:.4f} Hz\n"
            f"  c3 (eq. 4) = {c3:.4f} with (c1, c2) = ({gains.c1}, {gains.c2})\n"
            f"  non-trivial eigenvalues: {np.array2string(eig.nontrivial, precision=4)}  max |lambda| = {eig.max_abs:.4f}"
            f"  ({'stable' if eig.stable else 'unstable'}); trivial: {eig.trivial.tolist()} (rotation)\n"
            f"  Newton residual {g.residual:.1e} after {g.iterations} iterations")
    _emit(args, {"gait": g.as_dict(), "c3": c3, "eigenvalues": [complex(x) for x in eig.nontrivial],
                 "max_eig": eig.max_abs, "trivial_eigenvalues": eig.trivial}, text)
    return 0


# ------------------------------------------------------------------ surface
def _surface(args):
    from .sweeps import compute_gait_surface

    return compute_gait_surface(np.linspace(1.0, 1.14, args.n), np.linspace(0.05, 0.4, args.n),
                                workers=args.workers, progress=_progress(args), scheduler=args.scheduler)


def _fraction(me) -> float:
    found = np.isfinite(me)
    return float(np.sum(me[found] < 1.0) / max(1, found.sum()))


def cmd_surface(args) -> int:
    from .figures import plot_surface

    t0 = time.perf_counter()
    surf = _surface(args)
    elapsed = time.perf_counter() - t0
    gains = LegAngleGains(args.c1, args.c2)
    results = {}
    for policy in ("fixed", "speed"):
        me = surf.max_eigenvalues(gains, policy)
        results[policy] = {"stable_fraction": _fraction(me), "max_eig": me}
    me_none = surf.max_eigenvalues(None)
    results["no_leg_law"] = {"stable_fraction": _fraction(me_none), "max_eig": me_none}
    n_found = int(surf.found.sum())
    out = []
    if args.out:
        out.append(str(plot_surface(surf, results["fixed"]["max_eig"], Path(args.out) / "fig6_gait_surface.png",
                   f"Fig. 6: max |eig|, (c1,c2)=({gains.c1},{gains.c2}), omega fixed: "
                   f"stable {results['fixed']['stable_fraction']:.0%}")))
        out.append(str(plot_surface(surf, results["speed"]["max_eig"], Path(args.out) / "fig6_gait_surface_omega_from_speed.png",
                   f"max |eig|, omega re-read from speed: stable {results['speed']['stable_fraction']:.0%}")))
    text = (f"gait surface {args.n}x{args.n}: beta_des in [1.0, 1.14], delta in [0.05, 0.4]; "
            f"{n_found}/{args.n ** 2} periodic gaits found in {elapsed:.2f} s\n"
            f"  speed range {np.nanmin(surf.field('v')):.3f} .. {np.nanmax(surf.field('v')):.3f} m/s\n"
            f"  stable fraction, (c1, c2) = ({gains.c1}, {gains.c2}), omega held fixed      : {results['fixed']['stable_fraction']:.3f}\n"
            f"  stable fraction, same gains, omega re-read from speed each step : {results['speed']['stable_fraction']:.3f}\n"
            f"  stable fraction, no leg-angle law (beta^TD held)                 : {results['no_leg_law']['stable_fraction']:.3f}")
    if out:
        text += "\n  wrote " + ", ".join(out)
    _emit(args, {"betas": surf.betas, "deltas": surf.deltas, "v": surf.field("v"), "omega": surf.field("omega"),
                 "n_found": n_found, "seconds": elapsed, "results": results, "figures": out}, text)
    return 0


# ------------------------------------------------------------------ cop
def cmd_cop(args) -> int:
    from .figures import plot_cop_map
    from .sweeps import compute_cop_map

    d1s = np.linspace(-0.015, 0.015, args.n)
    d2s = np.linspace(-0.015, 0.015, args.n)
    cop = compute_cop_map(d1s, d2s, v=args.v, beta=args.beta, workers=args.workers, progress=_progress(args),
                          scheduler=args.scheduler)
    i, j = np.unravel_index(np.nanargmin(cop.max_eig), cop.max_eig.shape)
    chosen = _cop_at(args.v, args.beta, -0.0075, -0.005)
    out = []
    if args.out:
        out.append(str(plot_cop_map(cop, Path(args.out) / "fig4_cop_map.png")))
    text = (f"COP map (conservative LLS, Table I cockroach column, v={args.v} m/s, beta={args.beta} rad), "
            f"{args.n}x{args.n} over d1, d2 in [-15, 15] mm\n"
            f"  gaits found: {int(np.isfinite(cop.max_eig).sum())}/{args.n ** 2}; "
            f"stable (max non-unity |eig| < 1): {int(np.sum(cop.max_eig < 1))}\n"
            f"  smallest max |eig| = {np.nanmin(cop.max_eig):.4f} at (d1, d2) = ({cop.d1s[j] * 1e3:.2f}, {cop.d2s[i] * 1e3:.2f}) mm\n"
            f"  paper's chosen COP (-7.5, -5) mm: max non-unity |eig| = {chosen:.4f}")
    if out:
        text += "\n  wrote " + ", ".join(out)
    _emit(args, {"d1s": cop.d1s, "d2s": cop.d2s, "max_eig": cop.max_eig, "chosen_cop_max_eig": chosen, "figures": out}, text)
    return 0


def _cop_at(v, beta, d1, d2) -> float:
    from .sweeps import _cop_row

    return float(_cop_row(d2, np.array([0.0, d1 / 2, d1]), v, beta, None)[-1])


# ------------------------------------------------------------------ stride
def cmd_stride(args) -> int:
    from .figures import plot_stride
    from .periodic_gait import find_periodic_gait
    from .return_map import ReturnMap
    from .stride import simulate_stride

    rm = ReturnMap()
    g = find_periodic_gait(rm, args.beta, args.delta)
    s = simulate_stride(rm, g)
    out = []
    if args.out:
        out.append(str(plot_stride(s, Path(args.out) / "fig7_stride.png",
                   f"Fig. 7: (v, delta, theta, theta_dot, beta) = ({g.v:.3f}, {g.delta}, {g.theta:.3f}, {g.theta_dot:.3f}, {g.beta_td})"
                   f", omega = {g.omega:.2f} rad/s")))
    text = (f"stride of the periodic gait at beta={g.beta_td}, delta={g.delta}: period {s.period:.4f} s "
            f"(left stance {s.t_right_td:.4f} s)\n"
            f"  fore-aft force {s.fy.min():+.3f} .. {s.fy.max():+.3f} N, lateral force {s.fx.min():+.3f} .. {s.fx.max():+.3f} N\n"
            f"  fore-aft velocity {s.vy.min():.3f} .. {s.vy.max():.3f} m/s, lateral {s.vx.min():+.3f} .. {s.vx.max():+.3f} m/s\n"
            f"  theta {s.theta.min():+.4f} .. {s.theta.max():+.4f} rad, theta_dot {s.theta_dot.min():+.3f} .. {s.theta_dot.max():+.3f} rad/s\n"
            f"  mean forward speed {s.y[-1] / s.period:.4f} m/s")
    if out:
        text += "\n  wrote " + ", ".join(out)
    _emit(args, {"gait": g.as_dict(), "period": s.period, "t_right_td": s.t_right_td, "figures": out,
                 "mean_forward_speed": s.y[-1] / s.period}, text)
    return 0


# ------------------------------------------------------------------ table
def packaged_data_path(name: str) -> Path:
    """Where ``lls_control/data/<name>`` lives in the source tree (the tables this CLI writes)."""
    import lls_control

    return Path(lls_control.__file__).resolve().parent / "data" / name


def cmd_table(args) -> int:
    from lls_control.gait_table import write_gait_csv

    from .gait_table_builder import TABLE_DELTA, build_gait_points
    from .return_map import ReturnMap

    betas = np.linspace(args.beta_min, args.beta_max, args.n)
    if args.incline is None:
        pts, _ = build_gait_points(ReturnMap(), betas)
        where = ""
    else:
        from .gait_table_builder import incline_gait_points
        from .incline import Incline

        if not args.csv:
            raise ValueError("--incline needs --csv PATH (the packaged table is the level one)")
        pts = incline_gait_points(Incline(np.radians(args.incline), np.radians(args.heading)), betas)
        where = f" on a {args.incline:g} deg incline (heading {args.heading:g} deg from uphill)"
    path = Path(args.csv) if args.csv else packaged_data_path("gait_table.csv")
    write_gait_csv(path, pts)
    lines = [f"gait table at delta = {TABLE_DELTA} rad{where}, {len(pts)} gaits, written to {path}",
             "  speed  beta_td  beta_lo   omega  T_step  max_eig"]
    lines += [f"  {p.speed:.3f}  {p.beta_des_td:.4f}  {p.beta_des_lo:.4f}  {p.omega:6.3f}  {p.step_period:.4f}  {p.max_eig:.3f}" for p in pts]
    _emit(args, {"path": str(path), "points": [asdict(p) for p in pts]}, "\n".join(lines))
    return 0


# ------------------------------------------------------------------ gains
def cmd_gains(args) -> int:
    from .figures import plot_gains
    from .gait_table_builder import build_gait_points
    from .return_map import ReturnMap
    from .sweeps import batched_max_eigenvalues

    surf = _surface(args)
    _, table_jacs = build_gait_points(ReturnMap(), np.linspace(1.0, 1.14, 15))
    table_jacs = np.array(table_jacs)
    c1s = np.linspace(-1.0, 1.0, args.grid)
    c2s = np.linspace(-1.0, 1.0, args.grid)
    frac = np.zeros((len(c1s), len(c2s)))
    worst = np.zeros_like(frac)
    found = surf.found
    for a, c1 in enumerate(c1s):
        for b, c2 in enumerate(c2s):
            g = LegAngleGains(float(c1), float(c2))
            me = batched_max_eigenvalues(surf.jacobians, g, 0.0)
            frac[a, b] = np.sum(me[found] < 1.0) / found.sum()
            worst[a, b] = np.nanmax(batched_max_eigenvalues(table_jacs, g, 0.0))
    score = frac - 1e-3 * worst  # largest fraction, then smallest worst case
    a, b = np.unravel_index(np.argmax(score), score.shape)
    best = (float(c1s[a]), float(c2s[b]))
    a2, b2 = np.unravel_index(np.argmin(worst), worst.shape)
    paper = LegAngleGains()
    me_p = batched_max_eigenvalues(surf.jacobians, paper, 0.0)
    paper_frac = float(np.sum(me_p[found] < 1.0) / found.sum())
    paper_worst = float(np.nanmax(batched_max_eigenvalues(table_jacs, paper, 0.0)))
    out = []
    if args.out:
        out.append(str(plot_gains(c1s, c2s, frac, Path(args.out) / "gains_stable_fraction.png", best=best)))
    text = (f"gains search over c1, c2 in [-1, 1] ({args.grid}x{args.grid}), surface {args.n}x{args.n}, omega held\n"
            f"  paper (0.18, -0.02): stable fraction {paper_frac:.3f}, worst |eig| over the gait table {paper_worst:.3f}\n"
            f"  best fraction ({best[0]:.2f}, {best[1]:.2f}): stable fraction {frac[a, b]:.3f}, worst |eig| over the table {worst[a, b]:.3f}\n"
            f"  smallest worst-case |eig| over the table at ({c1s[a2]:.2f}, {c2s[b2]:.2f}): {worst[a2, b2]:.3f} "
            f"(stable fraction {frac[a2, b2]:.3f})")
    if out:
        text += "\n  wrote " + ", ".join(out)
    _emit(args, {"c1s": c1s, "c2s": c2s, "stable_fraction": frac, "table_worst_eig": worst, "best": best,
                 "best_fraction": frac[a, b], "paper_fraction": paper_frac, "paper_table_worst": paper_worst,
                 "min_worst": (float(c1s[a2]), float(c2s[b2]), float(worst[a2, b2])), "figures": out}, text)
    return 0


# ------------------------------------------------------------------ incline
def cmd_incline(args) -> int:
    from dataclasses import replace

    from .figures import plot_incline
    from .incline_gaits import continue_over_incline
    from .params import ADOPTED_CONVENTIONS, SECTION_IV_A

    for name in ("min_deg", "max_deg"):
        value = getattr(args, name)
        if not (np.isfinite(value) and -90.0 <= value <= 90.0):
            raise ValueError(f"--{name.replace('_', '-')} must be in [-90, 90] deg, got {value!r}")
    if not args.min_deg <= 0.0 <= args.max_deg:
        raise ValueError(f"need --min-deg <= 0 <= --max-deg (the branch starts on level ground), "
                         f"got {args.min_deg!r}, {args.max_deg!r}")
    degs = np.arange(args.min_deg, args.max_deg + 1e-9, args.step_deg)
    gains = LegAngleGains(args.c1, args.c2)
    params = SECTION_IV_A if args.crank_length is None else replace(SECTION_IV_A, l_dev=args.crank_length)
    rows = continue_over_incline(np.radians(degs), args.beta, args.delta, params, gains=gains)
    claw = None
    if args.claw_release is not None:
        claw = continue_over_incline(np.radians(degs), args.beta, args.delta, params, gains=gains,
                                     conventions=replace(ADOPTED_CONVENTIONS, liftoff_on="claw"),
                                     release_angle=args.claw_release)
    found = [(d, r) for d, r in zip(degs, rows) if r is not None]
    lines = [f"periodic gaits at beta_des^TD = {args.beta} rad, delta = {args.delta} rad, up (+) and down (-) "
             f"the fall line; gains (c1, c2) = ({gains.c1}, {gains.c2}); crank l_dev = {params.l_dev:g} m",
             "  alpha[deg]  v[m/s]  omega  T_step  max|eig|  |heading eig|  crank[J]  damper[J]  gravity[J]"
             "  balance[J]  lateral[N s]  fore-aft[N s]  min force[N]"]
    for d, r in found:
        g, b = r.gait, r.balance
        lines.append(f"  {d:+9.2f}  {g.v:6.4f}  {g.omega:5.2f}  {g.step_period:.4f}  {r.max_eig:8.4f}  "
                     f"{abs(r.heading_eigenvalue):13.4f}  {b.crank_work:8.4f}  {b.damper_loss:9.4f}  "
                     f"{b.gravity_work:+10.4f}  {b.residual:+10.1e}  {b.lateral_impulse:+12.4f}  "
                     f"{b.fore_aft_impulse:+13.4f}  {b.min_force:+12.3f}")
    if found:
        lo, hi = found[0][0], found[-1][0]
        ends = [f"{'folds before ' if edge != end else 'grid ends at '}{end:+.2f}"
                for edge, end in ((lo, degs[0]), (hi, degs[-1]))]
        lines.append(f"gaits found from {lo:+.2f} to {hi:+.2f} deg (downhill: {ends[0]}, uphill: {ends[1]} deg)")
        pushes = all(r.balance.lateral_impulse > 0.0 for _, r in found)
        lines.append("lateral impulse: " + ("pushes away from the foot at every incline (no push-pull crossing "
                                             "with the spring leg)" if pushes else "changes sign"))
    if claw is not None:
        found_claw = [(d, r) for d, r in zip(degs, claw) if r is not None]
        lines.append(f"clawed foot released at beta^LO = {args.claw_release} rad (it holds tension): "
                     + (f"gaits from {found_claw[0][0]:+.2f} to {found_claw[-1][0]:+.2f} deg" if found_claw
                        else "no gait"))
        lines += [f"  {d:+9.2f}  v {r.gait.v:6.4f}  omega {r.gait.omega:5.2f}  lateral {r.balance.lateral_impulse:+.4f}"
                  f" N s  fore-aft {r.balance.fore_aft_impulse:+.4f} N s  force {r.balance.min_force:+.2f}.."
                  f"{r.balance.peak_force:+.2f} N" for d, r in found_claw]
    out = []
    if args.out:
        out.append(str(plot_incline(rows, Path(args.out) / "incline_gaits.png",
                                    f"rigid-body LLS on an incline, beta_des^TD = {args.beta}, delta = {args.delta}",
                                    claw, args.claw_release)))
        lines.append("wrote " + ", ".join(out))
    data = [{"alpha_deg": d, "gait": r.gait.as_dict(), "max_eig": r.max_eig,
             "heading_eig": abs(r.heading_eigenvalue), "balance": asdict(r.balance)} for d, r in found]
    _emit(args, {"rows": data, "figures": out}, "\n".join(lines))
    return 0


# ------------------------------------------------------------------ climb-design
def cmd_climb_design(args) -> int:
    from dataclasses import replace

    from .figures import plot_stride_feedback
    from .incline_gaits import stance_balance
    from .incline import Incline
    from .return_map import ReturnMap
    from .stability import stance_jacobian
    from .stride_feedback import best_leg_angle_law, climbing_gait, design_stride_feedback, run_strides

    alpha = np.radians(args.incline)
    rm, gait = climbing_gait(alpha, args.crank_length, args.beta, args.delta)
    balance = stance_balance(rm, gait)
    feedback = design_stride_feedback(rm, gait)
    law = best_leg_angle_law(stance_jacobian(rm, gait))
    kick = feedback.x_star + np.array([args.kick, args.kick, 0.0, 0.0])
    fed, held = run_strides(rm, feedback, kick, 2 * args.strides), run_strides(rm, feedback.held(), kick,
                                                                               2 * args.strides)
    still = run_strides(rm, feedback.held(), feedback.x_star, 2 * args.strides)
    p = rm.params
    robust = []
    for name, change in (("c +30 %", {"c": 1.3 * p.c}), ("c -30 %", {"c": 0.7 * p.c}), ("m +5 %", {"m": 1.05 * p.m}),
                         ("k -10 %", {"k": 0.9 * p.k}), ("I +20 %", {"I": 1.2 * p.I})):
        other = ReturnMap(replace(p, **change), rm.conventions, incline=rm.incline)
        r = run_strides(other, feedback, feedback.x_star, 2 * args.strides)
        robust.append({"model": name, "strides": r.strides, "failure": r.failure, "speed": float(r.states[-1, 0])})
    for deg in (args.incline - 1.0, args.incline + 1.0, args.incline + 2.0):
        other = ReturnMap(p, rm.conventions, incline=Incline(float(np.radians(deg)), 0.0, rm.incline.g))
        r = run_strides(other, feedback, feedback.x_star, 2 * args.strides)
        robust.append({"model": f"{deg:g} deg", "strides": r.strides, "failure": r.failure,
                       "speed": float(r.states[-1, 0])})
    open_eig, closed_eig = np.abs(feedback.open_loop_eigenvalues()), np.abs(feedback.closed_loop_eigenvalues())
    lines = [
        f"climbing gait at {args.incline:g} deg uphill, crank l_dev = {args.crank_length:g} m, beta_des^TD = "
        f"{args.beta:g} rad, delta = {args.delta:g} rad (rigid-body model, Section IV-A otherwise):",
        f"  v {gait.v:.4f} m/s, omega {gait.omega:.3f} rad/s, stance {gait.step_period:.4f} s",
        f"  per stance: crank {balance.crank_work:.4f} J = gravity {balance.gravity_work:.4f} J + damper "
        f"{balance.damper_loss:.4f} J (residual {balance.residual:+.1e} J); leg force peak {balance.peak_force:.2f} N "
        f"(spring compression {1e3 * balance.peak_force / p.k:.1f} mm)",
        f"  crank torque: mean {balance.crank_work / (gait.omega * gait.step_period):.3f} N m over the stance, at "
        f"most {balance.peak_force * args.crank_length:.3f} N m (peak force x l_dev)",
        f"  inputs held: max |eig| {open_eig.max():.3f}; from the gait itself the rounding grows until stance "
        f"{still.stances + 1} fails" if still.failure else f"  inputs held: max |eig| {open_eig.max():.3f}",
        f"  eq. (2), best over c1, c2 in [-2, 2] and d omega/d v in [-200, 200]: max |eig| {law[0]:.3f} "
        f"at (c1, c2) = ({law[1]:g}, {law[2]:g}), slope {law[3]:g}",
        f"  state feedback on (beta^TD, omega) (LQR): max |eig| {closed_eig.max():.3f}; K = "
        + np.array2string(feedback.K, precision=3, suppress_small=True).replace(chr(10), ""),
        f"  from a kick of {args.kick:g} in v [m/s] and delta [rad]: feedback {fed.strides} strides"
        + (f" ({fed.failure})" if fed.failure else "") + f", held {held.stances} stances"
        + (f" ({held.failure})" if held.failure else ""),
        "  the feedback on other models (from the gait): " + "; ".join(
            f"{r['model']} {r['strides']} strides at {r['speed']:.3f} m/s"
            + (f" ({r['failure']})" if r["failure"] else "") for r in robust),
    ]
    out = []
    if args.out:
        out.append(str(plot_stride_feedback(held, fed, feedback.x_star, Path(args.out) / "climb_design.png",
                                            f"{args.incline:g} deg climb, l_dev = {1e3 * args.crank_length:g} mm, "
                                            f"delta = {args.delta:g}: a kick of {args.kick:g} in v and delta")))
        lines.append("wrote " + ", ".join(out))
    data = {"gait": gait.as_dict(), "balance": dict(asdict(balance), residual=balance.residual),
            "held_max_eig": float(open_eig.max()),
            "leg_angle_law_best": {"max_eig": law[0], "c1": law[1], "c2": law[2], "omega_slope": law[3]},
            "feedback_max_eig": float(closed_eig.max()), "K": feedback.K, "kick": args.kick,
            "feedback_strides": fed.strides, "feedback_failure": fed.failure, "held_stances": held.stances,
            "held_failure": held.failure, "held_from_gait_stances": still.stances, "robustness": robust,
            "figures": out}
    _emit(args, data, "\n".join(lines))
    return 0


# ------------------------------------------------------------------ speed-step
def cmd_speed_step(args) -> int:
    from lls_control.gait_table import GaitTable

    from .figures import plot_speed_step_plans
    from .return_map import ReturnMap
    from .speed_step_plan import fewest_stances, held_speeds, plan_speed_step

    if len(args.steps) % 2:
        raise ValueError(f"--steps takes pairs of speeds (from to ...), got {len(args.steps)} numbers")
    rm, table = ReturnMap(), GaitTable.default()
    plans, rows, lines = [], [], ["speed steps through the rigid-body return map (the shipped gait table's gaits):"]
    for v_from, v_to in zip(args.steps[::2], args.steps[1::2]):
        plan = (plan_speed_step(rm, table, v_from, v_to, args.stances) if args.stances
                else fewest_stances(rm, table, v_from, v_to))
        held = held_speeds(rm, plan, args.hold)
        plans.append(plan)
        rows.append(dict(plan.as_dict(), held_speed_range=[float(held.min()), float(held.max())]))
        lines.append(f"  {v_from:g} -> {v_to:g} m/s: {plan.stances} stances, "
                     + ("on the target gait" if plan.reached else "target NOT reached")
                     + f" (|error| {np.abs(plan.terminal_error).max():.3f} of the tolerance's units), then "
                     f"{args.hold} stances on its inputs at {held.min():.4f}-{held.max():.4f} m/s; "
                     f"delta up to {plan.states[:, 1].max():.3f} rad")
        lines += [f"    stance {k}: v {x[0]:.3f} m/s, delta {x[1]:+.3f} rad -> beta^TD {b:.3f} rad, "
                  f"omega {o:.2f} rad/s" for k, (x, b, o) in enumerate(zip(plan.states, plan.beta_td, plan.omega))]
    out = []
    if args.out:
        out.append(str(plot_speed_step_plans(plans, Path(args.out) / "speed_step_plans.png",
                                             "Speed steps in the rigid-body model: the inputs of each stance")))
        lines.append("wrote " + ", ".join(out))
    _emit(args, {"plans": rows, "figures": out}, "\n".join(lines))
    return 0


def cmd_brake_table(args) -> int:
    from lls_control.brake_plan import write_brake_csv
    from lls_control.gait_table import GaitTable

    from .return_map import ReturnMap
    from .speed_step_plan import brake_plans

    starts = np.round(np.arange(args.min_start, args.max_start + 1e-9, args.step), 6)
    drops = np.round(np.arange(args.step, args.max_drop + 1e-9, args.step), 6)
    t0 = time.perf_counter()
    table = GaitTable.from_csv(args.gait_table) if args.gait_table else GaitTable.default()
    plans = brake_plans(ReturnMap(), table, starts, drops)
    path = Path(args.csv) if args.csv else packaged_data_path("brake_plans.csv")
    write_brake_csv(path, plans)
    _emit(args, {"csv": str(path), "plans": len(plans), "starts": starts.tolist(), "drops": drops.tolist()},
          f"wrote {len(plans)} brake plans ({len(starts)} start speeds {starts[0]:g}-{starts[-1]:g} m/s x "
          f"{len(drops)} drops {drops[0]:g}-{drops[-1]:g} m/s) to {path} in {time.perf_counter() - t0:.0f} s")
    return 0


# ------------------------------------------------------------------ traverse
def cmd_traverse(args) -> int:
    from lls_control.gait_table import GaitTable

    from .figures import plot_traverse
    from .traverse import analyse_traverse, level_guess, traverse_branch

    if not (np.isfinite(args.max_deg) and 0.0 < args.max_deg <= 90.0):
        raise ValueError(f"--max-deg must be in (0, 90] deg, got {args.max_deg!r}")
    if not np.isfinite(args.heading):
        raise ValueError(f"--heading must be a finite angle [deg], got {args.heading!r}")
    if abs(np.sin(np.radians(args.heading))) < 1e-9:
        raise ValueError(f"--heading {args.heading:g} deg runs along the fall line: use lls_analysis incline there")
    table = GaitTable.default()
    lo, hi = table.speed_range
    if not lo <= args.speed <= hi:
        raise ValueError(f"--speed must be in the gait table's range [{lo:.3f}, {hi:.3f}] m/s, got {args.speed!r}")
    level = table.lookup(args.speed)
    degs = np.arange(0.0, args.max_deg + 1e-9, args.step_deg)
    branch = traverse_branch(np.radians(degs), np.radians(args.heading), level.beta_des_td, level.speed,
                             level_guess(level))
    rows = [None if found is None else analyse_traverse(*found) for found in branch]
    found = [(d, r) for d, r in zip(degs, rows) if r is not None]
    lines = [f"periodic strides across the fall line (heading {args.heading:g} deg from uphill) at v = "
             f"{level.speed:.4f} m/s and beta_TD = {level.beta_des_td:.4f} +- steer rad (touch-down angles held)",
             "  alpha[deg]  delta   omega  steer[rad]  T_left  T_right  max|eig|  crank[J]  damper[J]  "
             "gravity[J]  balance[J]  push_left[N s]  push_right[N s]  uphill peak force[N]"]
    for d, r in found:
        g = r.gait
        push = r.outward_impulses
        lines.append(f"  {d:9.2f}  {g.delta:+.3f}  {g.omega:5.2f}  {g.steer:+9.4f}  {g.stance_times[0]:.4f}  "
                     f"{g.stance_times[1]:.4f}  {r.max_eig:8.4f}  {r.crank_work:8.4f}  {r.damper_loss:9.4f}  "
                     f"{r.gravity_work:+10.1e}  {r.balance_residual:+10.1e}  {push[0]:+14.4f}  {push[1]:+15.4f}  "
                     f"{r.uphill_leg[2]:20.3f}")
    if found:
        end, last = found[-1]
        push, time, peak = last.uphill_leg
        there = (f"the uphill ({last.uphill_side}) leg pushes {push:+.4f} N s outward in a {1e3 * time:.1f} ms "
                 f"stance (peak {peak:.2f} N)")
        if end >= degs[-1] - 1e-9:
            lines.append(f"strides found from 0 to {end:.2f} deg; grid ends. There {there}")
        else:
            lines.append(f"strides found from 0 to {end:.2f} deg; the branch ends (no periodic stride beyond). "
                         f"There {there}: a compressive leg only pushes the body away from its foot, and a "
                         "steeper traverse would need the uphill leg to pull")
    else:
        lines.append("no periodic stride found")
    out = []
    if args.out and found:
        out.append(str(plot_traverse([r for _, r in found], Path(args.out) / "traverse_gaits.png",
                                     f"rigid-body LLS across the fall line (heading {args.heading:g} deg), "
                                     f"v = {level.speed:.3f} m/s")))
        lines.append("wrote " + ", ".join(out))
    data = [{"alpha_deg": d, "gait": asdict(r.gait), "max_eig": r.max_eig, "crank_work": r.crank_work,
             "damper_loss": r.damper_loss, "gravity_work": r.gravity_work, "outward_impulses": r.outward_impulses,
             "left": asdict(r.left), "right": asdict(r.right)} for d, r in found]
    _emit(args, {"rows": data, "figures": out}, "\n".join(lines))
    return 0


# ------------------------------------------------------------------ steer
def cmd_steer(args) -> int:
    """The heading hold's settings on a slope for a commanded speed (run_stack.sh --heading)."""
    from lls_control.gait_planner import initial_gait
    from lls_control.gait_table import GaitTable
    from lls_control.heading_hold import HeadingHoldParams
    from lls_control.speed_regulator import SpeedLoopParams

    from .incline import Incline
    from .traverse import traverse_hold

    if not np.isfinite(args.heading):
        raise ValueError(f"--heading must be a finite angle [deg], got {args.heading!r}")
    gait = initial_gait(GaitTable.default(), args.speed, SpeedLoopParams())   # ValueError outside the table
    incline = Incline(np.radians(args.incline), np.radians(args.heading))
    hold = traverse_hold(incline, gait, HeadingHoldParams())
    across = not incline.along_fall_line
    text = (f"heading hold at {args.speed:g} m/s (the table's {gait.speed:.3f} m/s gait) on a {args.incline:g} deg "
            f"incline, heading {args.heading:g} deg from uphill: " + (
                f"across the fall line, feed-forward {hold.feedforward:+.5f} rad (left +, right -), integral gain "
                f"{hold.integral_gain:g}" if across else "along the fall line, no steer"))
    _emit(args, {"across": across, "feedforward": hold.feedforward, "integral_gain": hold.integral_gain,
                 "table_speed": gait.speed}, text)
    return 0


def cmd_turn(args) -> int:
    """The rigid-body model's steady turns per speed (figure), and the planner's feed-forward (--table)."""
    from lls_control.gait_table import GaitTable
    from lls_control.turning_feedforward import write_turning_csv

    from .traverse import traverse_map
    from .turning import straight_guess, turning_branch, turning_eigenvalues, turning_gain_rows

    rm, table = traverse_map(), GaitTable.default()
    branches, ends = {}, {}
    for v in args.speeds:
        g = table.lookup(v)
        both = [turning_branch(rm, g.beta_des_td, g.speed, s * 0.01, max_yaw=args.max_yaw_rate * 2 * g.step_period,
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
    if args.table:
        rows, skipped = turning_gain_rows(rm, table.points)
        write_turning_csv(args.table, rows, "d steer / d yaw rate [rad per rad/s] of the rigid-body model's steady "
                          "turns about each gait of\ngait_table.csv (lls_sim.rigid_body.turning). Written by: "
                          "ros2 run lls_sim lls_analysis turn --table FILE")
        text += f"\nwrote {args.table} ({len(rows)} speeds; none next to the straight gait at {skipped} m/s)"
    if args.out:
        from .figures import turning_figure

        text += f"\nwrote {turning_figure(branches, Path(args.out) / 'turning.png')}"
    _emit(args, {"ends": ends}, text)
    return 0


# ------------------------------------------------------------------ parser
def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="lls_analysis", description="Rigid-body LLS model: gaits, stability, figures.")
    common = argparse.ArgumentParser(add_help=False)
    common.add_argument("--json", action="store_true", help="print machine-readable JSON")
    common.add_argument("--out", default=None, help="directory for PNG figures")
    common.add_argument("--quiet", action="store_true", help="no progress on stderr")
    common.add_argument("--workers", type=int, default=None, help="processes for sweeps (default: min(2, CPUs))")
    common.add_argument("--scheduler", default=None, metavar="tcp://HOST:PORT",
                        help="run the sweep's rows on this Dask distributed scheduler instead of local processes")
    sub = p.add_subparsers(dest="command", required=True)

    s = sub.add_parser("scale", parents=[common], help="Table I by dynamic scaling")
    s.add_argument("--mass", type=float, default=1.5)
    s.set_defaults(func=cmd_scale)

    for name, func, hlp in (("gait", cmd_gait, "one periodic gait"), ("stride", cmd_stride, "Fig. 7 stride")):
        s = sub.add_parser(name, parents=[common], help=hlp)
        s.add_argument("--beta", type=float, default=1.04)
        s.add_argument("--delta", type=float, default=0.16)
        s.add_argument("--c1", type=float, default=0.18)
        s.add_argument("--c2", type=float, default=-0.02)
        if name == "gait":
            s.add_argument("--sweep-conventions", action="store_true", help="the 32-combination convention sweep")
        s.set_defaults(func=func)

    s = sub.add_parser("surface", parents=[common], help="Fig. 6 gait surface and stable fraction")
    s.add_argument("--n", type=_grid_size, default=15)
    s.add_argument("--c1", type=float, default=0.18)
    s.add_argument("--c2", type=float, default=-0.02)
    s.set_defaults(func=cmd_surface)

    s = sub.add_parser("cop", parents=[common], help="Fig. 4 COP map (cockroach scale)")
    s.add_argument("--n", type=_grid_size, default=13)
    s.add_argument("--v", type=float, default=0.5, help="speed [m/s] (0.35 = Froude-scaled Fig. 7 speed)")
    s.add_argument("--beta", type=float, default=1.0)
    s.set_defaults(func=cmd_cop)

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
    s.set_defaults(func=cmd_table)

    s = sub.add_parser("gains", parents=[common], help="search (c1, c2) for the most stable surface")
    s.add_argument("--n", type=_grid_size, default=15)
    s.add_argument("--grid", type=_grid_size, default=41)
    s.set_defaults(func=cmd_gains)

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
    s.set_defaults(func=cmd_incline)

    s = sub.add_parser("traverse", parents=[common], help="periodic strides across the fall line of an incline")
    s.add_argument("--speed", type=float, default=1.0254638425877936,
                   help="the level gait's speed [m/s] (the gait table's; default: the Fig. 7 gait)")
    s.add_argument("--heading", type=float, default=90.0,
                   help="running direction from the uphill fall line [deg] (90: uphill on the right)")
    s.add_argument("--max-deg", type=float, default=20.0, help="steepest incline [deg]")
    s.add_argument("--step-deg", type=_positive_float, default=0.5, help="incline step [deg]")
    s.set_defaults(func=cmd_traverse)

    s = sub.add_parser("climb-design", parents=[common],
                       help="a longer crank and a stride-level state feedback up a steep slope (docs/slopes.md)")
    s.add_argument("--incline", type=incline_deg_argument, default=10.0, help="uphill incline [deg]")
    s.add_argument("--crank-length", type=_positive_float, default=0.03, help="eq. (1)'s l_dev [m]")
    s.add_argument("--beta", type=float, default=1.04, help="beta_des^TD [rad]")
    s.add_argument("--delta", type=float, default=0.4, help="heading at touch-down [rad]")
    s.add_argument("--kick", type=float, default=0.02, help="start off the gait by this in v [m/s] and delta [rad]")
    s.add_argument("--strides", type=int, default=60, help="strides to run (two stances each)")
    s.set_defaults(func=cmd_climb_design)
    s = sub.add_parser("speed-step", parents=[common],
                       help="the fewest stances of a speed step in the rigid-body model (docs/speed_range.md)")
    s.add_argument("--steps", type=float, nargs="+", metavar="V",
                   default=[0.9, 0.6, 1.0, 0.7, 1.2, 0.9, 0.6, 0.9, 1.4, 1.1], help="pairs of speeds: from to ... [m/s]")
    s.add_argument("--stances", type=_stance_count, default=None,
                   help="plan this many stances (default: the fewest that reach the target gait)")
    s.add_argument("--hold", type=_stance_count, default=20, help="stances on the target's inputs after the plan")
    s.set_defaults(func=cmd_speed_step)
    s = sub.add_parser("brake-table", parents=[common],
                       help="the 3-stance brake plans the gait planner starts a step down with (lls_control.brake_plan)")
    s.add_argument("--csv", default=None, help="output CSV (default: lls_control/data/brake_plans.csv)")
    s.add_argument("--gait-table", default=None,
                   help="the planner's gait table CSV the plans are for (default: the packaged, level one)")
    s.add_argument("--min-start", type=_positive_float, default=0.8, help="slowest start (gait-table) speed [m/s]")
    s.add_argument("--max-start", type=_positive_float, default=1.6, help="fastest start speed [m/s]")
    s.add_argument("--max-drop", type=_positive_float, default=0.2, help="largest drop of the table speed [m/s]")
    s.add_argument("--step", type=_positive_float, default=0.025, help="grid step of start and drop [m/s]")
    s.set_defaults(func=cmd_brake_table)
    s = sub.add_parser("steer", parents=[common],
                       help="the heading hold's feed-forward across the fall line, for a commanded speed")
    s.add_argument("--incline", type=incline_deg_argument, required=True, help="incline [deg] in [-90, 90]")
    s.add_argument("--heading", type=float, required=True,
                   help="running direction from the uphill fall line [deg] (90: uphill on the right)")
    s.add_argument("--speed", type=float, default=1.0, help="commanded robot speed [m/s]")
    s.set_defaults(func=cmd_steer)
    s = sub.add_parser("turn", parents=[common], help="steady turns per speed (figure) and the planner's turning "
                       "feed-forward (--table)")
    s.add_argument("--speeds", type=_positive_float, nargs="+", default=[0.6, 0.8, 1.0, 1.2, 1.4],
                   help="gait-table speeds [m/s]")
    s.add_argument("--max-yaw-rate", type=_positive_float, default=3.0, help="continue the turns up to [rad/s]")
    s.add_argument("--table", default=None, metavar="CSV",
                   help="write the feed-forward slopes (lls_control/data/turning_gains.csv)")
    s.set_defaults(func=cmd_turn)
    return p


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


def main(argv: Optional[Sequence[str]] = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        return int(args.func(args) or 0)
    except ValueError as exc:
        print(f"lls_analysis: error: {exc}", file=sys.stderr)
        return 2
    except BrokenPipeError:  # output piped into `head` etc.
        sys.stdout = None
        return 0


if __name__ == "__main__":
    sys.exit(main())
