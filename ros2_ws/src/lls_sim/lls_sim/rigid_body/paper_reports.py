"""The paper's figures and tables from the rigid-body model: Table I, the gait, Figs. 4, 6 and 7, the gains.

Library functions behind ``lls_analysis``'s subcommands (``lls_sim.rigid_body.cli``): each takes the
subcommand's options as keyword arguments (SI units, radians, inclines in degrees as on the command
line) and returns a :class:`Report`, the JSON data and the text the command prints.
"""
from __future__ import annotations

import time
from dataclasses import asdict
from pathlib import Path

import numpy as np

from lls_control.leg_angle_law import LegAngleGains, c3_coefficient

from .report import Report


def _surface(n, workers, progress, scheduler):
    from .sweeps import compute_gait_surface

    return compute_gait_surface(np.linspace(1.0, 1.14, n), np.linspace(0.05, 0.4, n),
                                workers=workers, progress=progress, scheduler=scheduler)


def _fraction(me) -> float:
    found = np.isfinite(me)
    return float(np.sum(me[found] < 1.0) / max(1, found.sum()))


def _cop_at(v, beta, d1, d2) -> float:
    from .sweeps import _cop_row

    return float(_cop_row(d2, np.array([0.0, d1 / 2, d1]), v, beta, None)[-1])


def scale(*, mass) -> Report:
    """Table I by geometric + Froude scaling."""
    from .params import COCKROACH_TABLE_I, ROBOT_TABLE_I
    from .scaling import scale_table_column

    scaled = scale_table_column(COCKROACH_TABLE_I, mass)
    rows = [(f, getattr(COCKROACH_TABLE_I, f), getattr(scaled, f), getattr(ROBOT_TABLE_I, f))
            for f in ("mass", "inertia", "leg_length", "stiffness", "stride_frequency")]
    text = "Table I by geometric + Froude scaling\n" + f"{'parameter':18s} {'cockroach':>10s} {'scaled':>12s} {'paper robot':>12s}\n"
    text += "\n".join(f"{n:18s} {a:10.4g} {b:12.5g} {c:12.4g}" for n, a, b, c in rows)
    return Report({"cockroach": asdict(COCKROACH_TABLE_I), "scaled": asdict(scaled), "paper_robot": asdict(ROBOT_TABLE_I)}, text)


def gait(*, sweep_conventions, beta, delta, c1, c2) -> Report:
    """One periodic gait (Section IV-A), its eigenvalues and c3 of eq. (4); or the 32-combination convention sweep."""
    from . import convention_sweep
    from .periodic_gait import find_periodic_gait
    from .return_map import ReturnMap
    from .stability import gait_eigenvalues

    if sweep_conventions:
        rows = convention_sweep.sweep_conventions()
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
        fig7 = convention_sweep.FIG7
        lines.append(f"paper Fig. 7: v={fig7['v']}, theta={fig7['theta']}, theta_dot={fig7['theta_dot']} at beta=1.04, delta=0.16")
        return Report({"rows": data}, "\n".join(lines))
    rm = ReturnMap()
    g = find_periodic_gait(rm, beta, delta)
    gains = LegAngleGains(c1, c2)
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
    return Report({"gait": g.as_dict(), "c3": c3, "eigenvalues": [complex(x) for x in eig.nontrivial],
                         "max_eig": eig.max_abs, "trivial_eigenvalues": eig.trivial}, text)


def surface(*, c1, c2, out_dir, n, workers, progress, scheduler) -> Report:
    """Fig. 6: the gait surface over (beta_des, delta) and its stable fractions under eq. (2)."""
    from .figures import plot_surface

    t0 = time.perf_counter()
    surf = _surface(n, workers, progress, scheduler)
    elapsed = time.perf_counter() - t0
    gains = LegAngleGains(c1, c2)
    results = {}
    for policy in ("fixed", "speed"):
        me = surf.max_eigenvalues(gains, policy)
        results[policy] = {"stable_fraction": _fraction(me), "max_eig": me}
    me_none = surf.max_eigenvalues(None)
    results["no_leg_law"] = {"stable_fraction": _fraction(me_none), "max_eig": me_none}
    n_found = int(surf.found.sum())
    out = []
    if out_dir:
        out.append(str(plot_surface(surf, results["fixed"]["max_eig"], Path(out_dir) / "fig6_gait_surface.png",
                   f"Fig. 6: max |eig|, (c1,c2)=({gains.c1},{gains.c2}), omega fixed: "
                   f"stable {results['fixed']['stable_fraction']:.0%}")))
        out.append(str(plot_surface(surf, results["speed"]["max_eig"], Path(out_dir) / "fig6_gait_surface_omega_from_speed.png",
                   f"max |eig|, omega re-read from speed: stable {results['speed']['stable_fraction']:.0%}")))
    text = (f"gait surface {n}x{n}: beta_des in [1.0, 1.14], delta in [0.05, 0.4]; "
            f"{n_found}/{n ** 2} periodic gaits found in {elapsed:.2f} s\n"
            f"  speed range {np.nanmin(surf.field('v')):.3f} .. {np.nanmax(surf.field('v')):.3f} m/s\n"
            f"  stable fraction, (c1, c2) = ({gains.c1}, {gains.c2}), omega held fixed      : {results['fixed']['stable_fraction']:.3f}\n"
            f"  stable fraction, same gains, omega re-read from speed each step : {results['speed']['stable_fraction']:.3f}\n"
            f"  stable fraction, no leg-angle law (beta^TD held)                 : {results['no_leg_law']['stable_fraction']:.3f}")
    if out:
        text += "\n  wrote " + ", ".join(out)
    return Report({"betas": surf.betas, "deltas": surf.deltas, "v": surf.field("v"), "omega": surf.field("omega"),
                         "n_found": n_found, "seconds": elapsed, "results": results, "figures": out}, text)


def cop(*, n, v, beta, workers, scheduler, out_dir, progress) -> Report:
    """Fig. 4: the COP map of the conservative LLS (Table I, cockroach column)."""
    from .figures import plot_cop_map
    from .sweeps import compute_cop_map

    d1s = np.linspace(-0.015, 0.015, n)
    d2s = np.linspace(-0.015, 0.015, n)
    cop = compute_cop_map(d1s, d2s, v=v, beta=beta, workers=workers, progress=progress,
                          scheduler=scheduler)
    i, j = np.unravel_index(np.nanargmin(cop.max_eig), cop.max_eig.shape)
    chosen = _cop_at(v, beta, -0.0075, -0.005)
    out = []
    if out_dir:
        out.append(str(plot_cop_map(cop, Path(out_dir) / "fig4_cop_map.png")))
    text = (f"COP map (conservative LLS, Table I cockroach column, v={v} m/s, beta={beta} rad), "
            f"{n}x{n} over d1, d2 in [-15, 15] mm\n"
            f"  gaits found: {int(np.isfinite(cop.max_eig).sum())}/{n ** 2}; "
            f"stable (max non-unity |eig| < 1): {int(np.sum(cop.max_eig < 1))}\n"
            f"  smallest max |eig| = {np.nanmin(cop.max_eig):.4f} at (d1, d2) = ({cop.d1s[j] * 1e3:.2f}, {cop.d2s[i] * 1e3:.2f}) mm\n"
            f"  paper's chosen COP (-7.5, -5) mm: max non-unity |eig| = {chosen:.4f}")
    if out:
        text += "\n  wrote " + ", ".join(out)
    return Report({"d1s": cop.d1s, "d2s": cop.d2s, "max_eig": cop.max_eig, "chosen_cop_max_eig": chosen, "figures": out}, text)


def stride(*, beta, delta, out_dir) -> Report:
    """Fig. 7: one stride of the periodic gait."""
    from .figures import plot_stride
    from .periodic_gait import find_periodic_gait
    from .return_map import ReturnMap
    from .stride import simulate_stride

    rm = ReturnMap()
    g = find_periodic_gait(rm, beta, delta)
    s = simulate_stride(rm, g)
    out = []
    if out_dir:
        out.append(str(plot_stride(s, Path(out_dir) / "fig7_stride.png",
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
    return Report({"gait": g.as_dict(), "period": s.period, "t_right_td": s.t_right_td, "figures": out,
                         "mean_forward_speed": s.y[-1] / s.period}, text)


def gains(*, grid, out_dir, n, workers, progress, scheduler) -> Report:
    """The search of (c1, c2) of eq. (2) for the most stable gait surface."""
    from .figures import plot_gains
    from .gait_table_builder import build_gait_points
    from .return_map import ReturnMap
    from .sweeps import batched_max_eigenvalues

    surf = _surface(n, workers, progress, scheduler)
    _, table_jacs = build_gait_points(ReturnMap(), np.linspace(1.0, 1.14, 15))
    table_jacs = np.array(table_jacs)
    c1s = np.linspace(-1.0, 1.0, grid)
    c2s = np.linspace(-1.0, 1.0, grid)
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
    if out_dir:
        out.append(str(plot_gains(c1s, c2s, frac, Path(out_dir) / "gains_stable_fraction.png", best=best)))
    text = (f"gains search over c1, c2 in [-1, 1] ({grid}x{grid}), surface {n}x{n}, omega held\n"
            f"  paper (0.18, -0.02): stable fraction {paper_frac:.3f}, worst |eig| over the gait table {paper_worst:.3f}\n"
            f"  best fraction ({best[0]:.2f}, {best[1]:.2f}): stable fraction {frac[a, b]:.3f}, worst |eig| over the table {worst[a, b]:.3f}\n"
            f"  smallest worst-case |eig| over the table at ({c1s[a2]:.2f}, {c2s[b2]:.2f}): {worst[a2, b2]:.3f} "
            f"(stable fraction {frac[a2, b2]:.3f})")
    if out:
        text += "\n  wrote " + ", ".join(out)
    return Report({"c1s": c1s, "c2s": c2s, "stable_fraction": frac, "table_worst_eig": worst, "best": best,
                         "best_fraction": frac[a, b], "paper_fraction": paper_frac, "paper_table_worst": paper_worst,
                         "min_worst": (float(c1s[a2]), float(c2s[b2]), float(worst[a2, b2])), "figures": out}, text)
