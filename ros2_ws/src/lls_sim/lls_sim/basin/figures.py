"""The basin figure: probability of recovery against perturbation size, per speed, both models."""
from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from scipy.special import expit  # noqa: E402

from .monte_carlo import GROUPS, fit_logistic  # noqa: E402
from .perturbation import MAX_SIZE, UNITS  # noqa: E402


def basin_figure(rows, path, bins: int = 6) -> Path:
    """One panel per perturbation group: binned recovery rate (markers) and the logistic fit (lines),
    the MuJoCo robot solid, the rigid-body model dashed, a colour per speed."""
    speeds = sorted({r.speed for r in rows})
    fig, axes = plt.subplots(1, len(GROUPS), figsize=(4.2 * len(GROUPS), 4.0), sharey=True)
    for ax, group in zip(axes, GROUPS):
        top = MAX_SIZE[group.split()[0]]
        edges = np.linspace(0.0, top, bins + 1)
        mids = 0.5 * (edges[1:] + edges[:-1])
        grid = np.linspace(0.0, top, 100)
        for k, v in enumerate(speeds):
            mine = [r for r in rows if r.speed == v and r.group == group]
            if not mine:
                continue
            sizes = np.array([abs(r.size) for r in mine])
            for model, style, marker in (("mujoco", "-", "o"), ("rigid", "--", "x")):
                ok = np.array([getattr(r, model) for r in mine], float)
                which = np.digitize(sizes, edges[1:-1])
                rate = [ok[which == b].mean() if np.any(which == b) else np.nan for b in range(bins)]
                color = f"C{k}"
                ax.plot(mids, rate, marker, color=color, ms=4, alpha=0.7)
                s50, w = fit_logistic(sizes, ok)
                if np.isfinite(s50):
                    ax.plot(grid, expit((s50 - grid) / w), style, color=color,
                            label=f"{v:g} m/s {'MuJoCo' if model == 'mujoco' else 'rigid'}")
                else:
                    ax.plot(grid, np.full_like(grid, 1.0 if s50 > 0 else 0.0), style, color=color,
                            label=f"{v:g} m/s {'MuJoCo' if model == 'mujoco' else 'rigid'}")
        ax.axhline(0.95, color="0.6", lw=0.8)
        ax.set_xlabel(f"|{group}| impulse [{UNITS[group.split()[0]]}]")
        ax.set_title(group)
    axes[0].set_ylabel("probability of recovery")
    axes[-1].legend(fontsize=6, loc="lower left", ncol=2)
    n = len(rows) // max(1, len(speeds))
    fig.suptitle(f"Basin of stability: {n} random perturbations per speed (solid/o: MuJoCo robot, "
                 "dashed/x: rigid-body model through its return map; grey: 95 %)")
    fig.tight_layout()
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
