"""Build the speed -> gait table (lls_control/data/gait_table.csv) from the rigid-body model.

The table is the family of periodic gaits at the fixed touch-down heading
delta = 0.16 rad (the paper's Fig. 7 gait) with beta_des^TD swept by
continuation over [0.87, 1.17] rad (:data:`TABLE_BETA_RANGE`): the paper's
range [1.0, 1.14] rad covers 0.58-1.20 m/s, and the speed loop needs gaits
beyond both ends of the robot's 0.6-1.4 m/s (it runs slower than the rigid
model's gait, lls_control.speed_regulator).  Along it the speed falls
monotonically as beta_des rises, so speed -> gait is a function; the Fig. 7
gait (beta_des = 1.04, 1.025 m/s) is on it.  max_eig is the largest
non-trivial |eigenvalue| with the paper's gains and omega held (see
stability.py): rows with max_eig >= 1 are periodic but not stable.
"""
from __future__ import annotations

import math
from typing import Optional, Sequence

import numpy as np

from lls_control.gait_table import GaitPoint
from lls_control.leg_angle_law import LegAngleGains

from .incline import Incline
from .periodic_gait import NoPeriodicGait, PeriodicGait, find_periodic_gait
from .return_map import ReturnMap, StanceFailure
from .stability import nontrivial_eigenvalues, stance_jacobian, step_jacobian
from .sweeps import check_grid

TABLE_DELTA = 0.16
#: beta_des^TD of the table's fastest and slowest gaits [rad]: 1.75 and 0.42 m/s.
TABLE_BETA_RANGE = (0.87, 1.17)


def gait_family_over_beta(rm: ReturnMap, betas: Sequence[float], delta: float = TABLE_DELTA,
                          guess: Optional[Sequence[float]] = None) -> list[PeriodicGait]:
    """Continuation along beta at fixed delta (starts from the beta nearest 1.04, from ``guess`` =
    (v, theta, theta_dot, omega) if given, and goes both ways)."""
    b = check_grid("betas", betas)
    start = int(np.argmin(np.abs(b - 1.04)))
    found: dict[int, PeriodicGait] = {}
    g0 = find_periodic_gait(rm, float(b[start]), delta, guess=guess)
    found[start] = g0
    for direction in (1, -1):
        prev = g0
        j = start + direction
        while 0 <= j < len(b):
            try:
                g = find_periodic_gait(rm, float(b[j]), delta, guess=(prev.v, prev.theta, prev.theta_dot, prev.omega))
            except (NoPeriodicGait, StanceFailure):
                break
            found[j] = prev = g
            j += direction
    return [found[j] for j in sorted(found)]


def build_gait_points(
    rm: ReturnMap, betas: Sequence[float], delta: float = TABLE_DELTA, gains: LegAngleGains = LegAngleGains(),
    guess: Optional[Sequence[float]] = None,
) -> tuple[list[GaitPoint], list[np.ndarray]]:
    """Gait points (sorted by speed, strictly increasing) and their stance Jacobians."""
    pts, jacs = [], []
    for g in gait_family_over_beta(rm, betas, delta, guess):
        D = stance_jacobian(rm, g)
        eig = nontrivial_eigenvalues(step_jacobian(D, gains)).max_abs
        pts.append(GaitPoint(g.v, g.beta_td, g.beta_lo, g.omega, rm.conventions.crank_phase_td, g.step_period,
                             g.delta, g.theta, g.theta_dot, eig))
        jacs.append(D)
    order = np.argsort([p.speed for p in pts])
    pts = [pts[i] for i in order]
    jacs = [jacs[i] for i in order]
    keep = [0] + [i for i in range(1, len(pts)) if pts[i].speed > pts[i - 1].speed]
    return [pts[i] for i in keep], [jacs[i] for i in keep]


def incline_gait_points(incline: Incline, betas: Sequence[float] = np.linspace(*TABLE_BETA_RANGE, 61),
                        delta: float = TABLE_DELTA) -> list[GaitPoint]:
    """The gait table of a running plane tilted by ``incline`` (up or down its fall line): the family over
    beta_des^TD at delta, started from the beta_des^TD = 1.04 gait continued from level ground
    (lls_sim.rigid_body.incline_gaits). ValueError if that gait has folded before this incline.
    (max_eig here is that of the level-ground eigenvalues' rule: the heading one is left out.)"""
    from .incline_gaits import gait_at_incline

    if not incline.along_fall_line:
        raise ValueError(f"no gait table across the fall line (heading {incline.heading!r} rad): the rigid-body "
                         "model's mirrored stances hold only up or down it (docs/slopes.md)")
    alpha = incline.alpha if math.cos(incline.heading) > 0.0 else -incline.alpha     # as an uphill angle
    rm, g = gait_at_incline(alpha, 1.04, delta, gravity=incline.g)
    return build_gait_points(rm, betas, delta, guess=(g.v, g.theta, g.theta_dot, g.omega))[0]
