"""PNG figures of the analysis: Fig. 4 (COP map), Fig. 6 (gait surface), Fig. 7 (stride), gains contour."""
from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.lines import Line2D  # noqa: E402
from matplotlib.patches import Patch  # noqa: E402
from matplotlib.ticker import MaxNLocator  # noqa: E402

#: round steps only (0.1, 0.2, 0.25, 0.5 and their decades) for levels and colour-bar ticks
NICE_STEPS = [1, 2, 2.5, 5, 10]
#: the stability boundary drawn on the eigenvalue maps
BOUNDARY_LABEL = "|eigenvalue| = 1: stable on the darker side"


def _save(fig, path) -> Path:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=120, bbox_inches="tight")
    plt.close(fig)
    return path


def nice_levels(hi: float, n: int = 30) -> np.ndarray:
    """About n filled-contour levels from 0 to at least hi, at a round step (e.g. 0.05)."""
    return MaxNLocator(nbins=n, steps=NICE_STEPS).tick_values(0.0, hi)


def nice_ticks(levels, n: int = 8) -> np.ndarray:
    """About n round colour-bar ticks (e.g. 0, 0.2, ..., 1.6) inside the levels' range."""
    ticks = MaxNLocator(nbins=n, steps=NICE_STEPS).tick_values(levels[0], levels[-1])
    return ticks[(ticks >= levels[0] - 1e-9) & (ticks <= levels[-1] + 1e-9)]


def _contour(ax, x, y, z, label, levels=None):
    """Filled grey map of z with round colour-bar ticks; legend handles of the red |eig| = 1 line and the blanks."""
    zz = np.ma.masked_invalid(z)
    if levels is None:
        hi = float(np.nanmax(z)) if np.isfinite(z).any() else 2.0
        levels = nice_levels(max(1.5, min(hi, 3.0)))
    cs = ax.contourf(x, y, np.clip(zz, levels[0], levels[-1]), levels=levels, cmap="gray")
    handles = []
    if np.nanmin(z) < 1.0 < np.nanmax(z):
        ax.contour(x, y, zz, levels=[1.0], colors="red", linewidths=1.5)
        handles.append(Line2D([], [], color="red", lw=1.5, label=BOUNDARY_LABEL))
    if not np.isfinite(z).all():
        handles.append(Patch(facecolor="white", edgecolor="0.6", label="no periodic gait found"))
    cb = plt.colorbar(cs, ax=ax, ticks=nice_ticks(levels))
    cb.set_label(label)
    return handles


def plot_cop_map(cop, path, chosen=(-0.0075, -0.005)) -> Path:
    """Fig. 4: max non-unity |eigenvalue| over fixed COP (d1, d2), cockroach scale, chosen COP marked."""
    fig, ax = plt.subplots(figsize=(6, 5))
    handles = _contour(ax, cop.d1s * 1e3, cop.d2s * 1e3, cop.max_eig, "max non-unity |eigenvalue|")
    ax.axvline(chosen[0] * 1e3, color="c", lw=1)
    ax.axhline(chosen[1] * 1e3, color="c", lw=1)
    star, = ax.plot(chosen[0] * 1e3, chosen[1] * 1e3, "c*", ms=12,
                    label=f"the paper's COP (d1, d2) = ({chosen[0] * 1e3:g}, {chosen[1] * 1e3:g}) mm")
    ax.legend(handles=handles + [star], loc="upper left", fontsize=8, framealpha=0.9)
    ax.set_xlabel("COP d1 of the left stance [mm] (negative = left of COM)")
    ax.set_ylabel("COP d2 [mm] (negative = behind COM)")
    ax.set_title(f"Fig. 4: conservative LLS, cockroach scale, v={cop.v} m/s, beta={cop.beta} rad")
    return _save(fig, path)


def plot_surface(surface, max_eig, path, title) -> Path:
    """Fig. 6: max |eigenvalue| over the gait surface (beta_des, delta); red line = 1."""
    fig, ax = plt.subplots(figsize=(6.5, 5))
    handles = _contour(ax, surface.deltas, surface.betas, max_eig, "max non-trivial |eigenvalue|")
    cs = ax.contour(surface.deltas, surface.betas, surface.field("v"), colors="tab:blue", linewidths=0.7,
                    levels=np.arange(0.5, 2.0, 0.1))
    ax.clabel(cs, fmt="v=%.1f", fontsize=7)
    speed = Line2D([], [], color="tab:blue", lw=0.7, label="speed v of the periodic gait [m/s]")
    # below the axes: inside, any corner hides part of the map or a speed label
    ax.legend(handles=handles + [speed], loc="upper center", bbox_to_anchor=(0.5, -0.12), ncol=2,
              fontsize=8, frameon=False)
    ax.set_xlabel("heading delta at touch-down [rad]")
    ax.set_ylabel("touch-down angle beta_des [rad]")
    ax.set_title(title, fontsize=9)
    return _save(fig, path)


def plot_stride(stride, path, title="Fig. 7: a periodic stride") -> Path:
    """Fig. 7: fore-aft and lateral force and velocity, body angle and rate over one stride."""
    fig, axs = plt.subplots(3, 2, figsize=(9, 7), sharex=True)
    t = stride.t
    panels = [
        (axs[0, 0], stride.fy, "fore-aft force [N]"),
        (axs[0, 1], stride.fx, "lateral force [N] (+ = right)"),
        (axs[1, 0], stride.vy, "fore-aft velocity [m/s]"),
        (axs[1, 1], stride.vx, "lateral velocity [m/s]"),
        (axs[2, 0], stride.theta, "body angle theta [rad]"),
        (axs[2, 1], stride.theta_dot, "body rate [rad/s]"),
    ]
    for ax, y, lab in panels:
        ax.plot(t, y, "k")
        ax.axvline(stride.t_right_td, color="gray", ls="--", lw=0.8)
        ax.set_ylabel(lab)
        ax.grid(alpha=0.3)
    axs[2, 0].set_xlabel("time [s] (left stance, then right)")
    axs[2, 1].set_xlabel("time [s]")
    fig.suptitle(title, fontsize=9)
    return _save(fig, path)


def plot_gains(c1s, c2s, fraction, path, paper=(0.18, -0.02), best=None) -> Path:
    """Contour of the stable fraction of the gait surface over the leg-law gains (c1, c2)."""
    fig, ax = plt.subplots(figsize=(6, 5))
    cs = ax.contourf(c1s, c2s, fraction.T, levels=np.linspace(0, 1, 21), cmap="viridis")
    plt.colorbar(cs, ax=ax).set_label("stable fraction of the gait surface")
    ax.plot(*paper, "r*", ms=12, label=f"paper {paper}")
    if best is not None:
        ax.plot(*best, "w^", ms=10, label=f"best ({best[0]:.2f}, {best[1]:.2f})")
    ax.set_xlabel("c1")
    ax.set_ylabel("c2")
    ax.legend(loc="lower left", fontsize=8)
    ax.set_title("Leg-angle law gains: stable fraction (omega fixed)")
    return _save(fig, path)


def plot_incline(rows, path, title: str, claw_rows=None, claw_release=None) -> Path:
    """Gaits against incline (docs/slopes.md): speed and omega; eigenvalues; energy per stance; impulses.

    ``rows``: InclineGait objects of one branch (alpha ascending, None where there is no gait);
    ``claw_rows``: the same for the clawed foot released at ``claw_release`` [rad], drawn dashed on the
    speed and impulse panels.
    """
    found = [r for r in rows if r is not None]
    deg = np.degrees([r.incline.alpha for r in found])
    fig, axes = plt.subplots(2, 2, figsize=(11, 7.5), sharex=True)
    ax = axes[0, 0]
    ax.plot(deg, [r.gait.v for r in found], "C0-o", ms=3, label="speed v [m/s]")
    ax.set_ylabel("speed at touch-down [m/s]")
    omega_ax = ax.twinx()
    omega_ax.plot(deg, [r.gait.omega for r in found], "C1-s", ms=3, label="crank omega [rad/s]")
    omega_ax.set_ylabel("crank omega, eq. (1) [rad/s]", color="C1")
    claws = [r for r in (claw_rows or []) if r is not None]
    claw_label = f"clawed foot, released at beta^LO = {claw_release:g} rad" if claws else ""
    if claws:
        ax.plot(np.degrees([r.incline.alpha for r in claws]), [r.gait.v for r in claws], "C0--", lw=1,
                label=f"speed, {claw_label}")
    ax.legend(handles=ax.get_lines() + omega_ax.get_lines(), loc="upper left", fontsize=8)
    ax.set_title("periodic gait at fixed beta_des^TD and delta")
    ax = axes[0, 1]
    ax.plot(deg, [r.max_eig for r in found], "C3-o", ms=3, label="max |eigenvalue| (all five)")
    ax.plot(deg, [abs(r.heading_eigenvalue) for r in found], "k--", label="|heading eigenvalue| (-1 on level ground)")
    others = [np.max(np.abs(np.delete(r.eigenvalues, np.argmin(np.abs(r.eigenvalues - r.heading_eigenvalue)))))
              for r in found]
    ax.plot(deg, others, "C2-^", ms=3, label="max |eigenvalue| of the other four")
    ax.axhline(1.0, color="0.5", lw=0.8)
    ax.set_ylabel("|eigenvalue| of the step map")
    ax.set_title("stability (leg-angle law, eqs. 2-4)")
    ax.legend(fontsize=8)
    balances = [r.balance for r in found]
    _balance_panel(axes[1, 0], deg, balances, "energy per stance [J]", "energy balance: crank = damper + gravity",
                   (("crank_work", "C1-o", "crank work"), ("damper_loss", "C0-s", "damper loss"),
                    ("gravity_work", "C2-^", "work against gravity")))
    _balance_panel(axes[1, 1], deg, balances, "leg impulse on the body per stance [N s]",
                   "leg impulse (push-only spring leg)",
                   (("lateral_impulse", "C4-o", "lateral impulse (+ pushes away from the foot)"),
                    ("fore_aft_impulse", "C5-s", "fore-aft impulse (+ forward)")))
    if claws:
        cdeg = np.degrees([r.incline.alpha for r in claws])
        axes[1, 1].plot(cdeg, [r.balance.lateral_impulse for r in claws], "C4--", lw=1, label=f"lateral, {claw_label}")
        axes[1, 1].plot(cdeg, [r.balance.fore_aft_impulse for r in claws], "C5--", lw=1,
                        label=f"fore-aft, {claw_label}")
        axes[1, 1].set_title("leg impulse (solid: push-only spring leg)")
        axes[1, 1].legend(fontsize=7)
    fig.suptitle(title)
    fig.subplots_adjust(wspace=0.45, hspace=0.25)
    return _save(fig, path)


def plot_traverse(rows, path, title: str) -> Path:
    """Strides across the fall line against incline (docs/slopes.md): the legs' steer and the heading at
    touch-down; the stance times; the stride's eigenvalues; each leg's outward lateral impulse.
    ``rows``: TraverseAnalysis objects, alpha ascending."""
    deg = np.degrees([r.incline.alpha for r in rows])
    fig, axes = plt.subplots(2, 2, figsize=(11, 7.5), sharex=True)
    ax = axes[0, 0]
    ax.plot(deg, [r.gait.steer for r in rows], "C0-o", ms=3, label="steer [rad] (left +, right -)")
    ax.plot(deg, [r.gait.delta for r in rows], "C1-s", ms=3, label="delta at the left touch-down [rad]")
    ax.set_ylabel("[rad]")
    ax.set_title("touch-down angles beta_TD +- steer hold the course")
    ax.legend(fontsize=8)
    ax = axes[0, 1]
    for i, (side, style) in enumerate((("left", "C2-o"), ("right", "C3-s"))):
        ax.plot(deg, [1e3 * r.gait.stance_times[i] for r in rows], style, ms=3, label=f"{side} stance")
    ax.set_ylabel("stance time [ms]")
    ax.set_title("stance times")
    ax.legend(fontsize=8)
    ax = axes[1, 0]
    ax.plot(deg, [r.max_eig for r in rows], "C3-o", ms=3, label="max |eigenvalue| (stride, angles held)")
    ax.axhline(1.0, color="0.5", lw=0.8)
    ax.set_ylabel("|eigenvalue| of the stride map")
    ax.set_xlabel("incline alpha [deg]")
    ax.set_title("stability without a heading loop")
    ax.legend(fontsize=8)
    ax = axes[1, 1]
    for i, (side, style) in enumerate((("left", "C4-o"), ("right", "C5-s"))):
        up = " (uphill)" if rows[0].uphill_side == side else " (downhill)"
        ax.plot(deg, [r.outward_impulses[i] for r in rows], style, ms=3, label=f"{side} leg{up}")
    ax.axhline(0.0, color="0.5", lw=0.8)
    ax.set_ylabel("lateral impulse away from the foot [N s]")
    ax.set_xlabel("incline alpha [deg]")
    ax.set_title("lateral push per stance (+ pushes, - would pull)")
    ax.legend(fontsize=8)
    fig.suptitle(title)
    fig.subplots_adjust(wspace=0.3, hspace=0.25)
    return _save(fig, path)


def _balance_panel(ax, deg, balances, ylabel: str, title: str, series) -> None:
    """One panel of StanceBalance fields against incline: (field, style, label) per line, and the zero line."""
    for name, style, label in series:
        ax.plot(deg, [getattr(b, name) for b in balances], style, ms=3, label=label)
    ax.axhline(0.0, color="0.5", lw=0.8)
    ax.set_ylabel(ylabel)
    ax.set_xlabel("incline alpha [deg] (positive: uphill)")
    ax.set_title(title)
    ax.legend(fontsize=8)


def plot_stride_feedback(held, fed, x_star, path, title: str) -> Path:
    """Touch-down states per stance under the stride feedback and with the inputs held
    (lls_sim.rigid_body.stride_feedback.StrideRun), as deviations from the gait; a cross where a run ended."""
    names = ("v [m/s]", "delta [rad]", "theta [rad]", "theta_dot [rad/s]")
    fig, ax = plt.subplots(2, 2, figsize=(11, 7), sharex=True)
    for i, axis in enumerate(ax.flat):
        for run, style, label in ((fed, "o-", "state feedback on (beta^TD, omega)"),
                                  (held, "s--", "inputs held (no feedback)")):
            dev = run.states[:, i] - x_star[i]
            axis.plot(np.arange(len(dev)), dev, style, ms=3, label=label)
            if run.failure:
                axis.plot(len(dev) - 1, dev[-1], "x", color="C3", ms=10, mew=2)
        axis.axhline(0.0, color="0.6", lw=0.8)
        axis.set_ylabel(f"{names[i]} - gait")
        axis.set_xlabel("stance (touch-down)")
    ax[0, 0].legend(fontsize=8)
    fig.suptitle(title)
    fig.tight_layout()
    return _save(fig, path)


def plot_speed_step_plans(plans, path, title: str) -> Path:
    """Speed steps planned through the rigid-body return map (lls_sim.rigid_body.speed_step_plan): per
    stance, the touch-down speed and heading delta, and the two inputs, beta^TD and eq. (1)'s omega."""
    fig, ax = plt.subplots(2, 2, figsize=(11, 7), sharex=True)
    for i, plan in enumerate(plans):
        k = np.arange(plan.stances + 1)
        label = f"{plan.start.speed:g} -> {plan.target.speed:g} m/s ({plan.stances} stances)"
        ax[0, 0].plot(k, plan.states[:, 0], "o-", ms=4, color=f"C{i}", label=label)
        ax[0, 0].axhline(plan.target.speed, color=f"C{i}", lw=0.6, ls=":")
        ax[0, 1].plot(k, plan.states[:, 1], "o-", ms=4, color=f"C{i}")
        ax[1, 0].step(k, np.r_[plan.beta_td, plan.target.beta_des_td], "-", where="post", color=f"C{i}")
        ax[1, 1].step(k, np.r_[plan.omega, plan.target.omega], "-", where="post", color=f"C{i}")
    for axis, name in zip(ax.flat, ("speed v at touch-down [m/s]", "heading delta at touch-down [rad]",
                                    "beta^TD of the stance [rad]", "crank omega of the stance [rad/s]")):
        axis.set_ylabel(name)
        axis.set_xlabel("stance (the target gait's inputs from the last one on)")
        axis.xaxis.set_major_locator(MaxNLocator(integer=True))
    ax[0, 0].legend(fontsize=8)
    fig.suptitle(title)
    fig.tight_layout()
    return _save(fig, path)


def turning_figure(branches: dict, path) -> Path:
    """Steady turns of the rigid-body model: steer against yaw rate per speed ({speed: [TurningGait]}),
    with the radius on a second panel."""
    fig, (ax, ax_r) = plt.subplots(1, 2, figsize=(11, 4.2))
    for speed, gaits in sorted(branches.items()):
        rates = np.array([g.yaw_rate for g in gaits])
        line, = ax.plot(rates, [g.steer for g in gaits], label=f"{speed:.2f} m/s")
        turning = np.abs(rates) > 1e-9
        ax_r.plot(rates[turning], [abs(g.radius) for g, t in zip(gaits, turning) if t], color=line.get_color())
    ax.set_xlabel("yaw rate [rad/s] (+ counter-clockwise)")
    ax.set_ylabel("steer [rad] (left leg beta + steer, right beta - steer)")
    ax.set_title("Steady turns of the rigid-body LLS")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    ax_r.set_xlabel("yaw rate [rad/s]")
    ax_r.set_ylabel("radius [m]")
    ax_r.set_yscale("log")
    ax_r.set_title("Turn radius (the branch ends where Newton finds no turn)")
    ax_r.grid(True, alpha=0.3)
    return _save(fig, path)
