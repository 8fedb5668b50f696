"""One periodic stride (a left and a right stance) of the rigid-body LLS, as time series (Fig. 7)."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from lls_control.conventions import angle_from_direction

from .periodic_gait import PeriodicGait
from .return_map import ReturnMap


@dataclass(frozen=True)
class Stride:
    """Time series over a stride, paper frame: forces on the body and COM velocity (x lateral, y fore-aft)."""

    t: np.ndarray
    x: np.ndarray
    y: np.ndarray
    theta: np.ndarray
    theta_dot: np.ndarray
    vx: np.ndarray  # lateral velocity
    vy: np.ndarray  # fore-aft velocity
    fx: np.ndarray  # lateral force
    fy: np.ndarray  # fore-aft force
    t_right_td: float  # time of the second (right) touch-down
    period: float


def simulate_stride(rm: ReturnMap, gait: PeriodicGait) -> Stride:
    """Integrate the left stance from the gait's touch-down state, then the mirrored right stance."""
    left = rm.stance_trajectory(gait.v, gait.delta, gait.theta, gait.theta_dot, gait.beta_td, gait.omega, "left")
    s_lo = left.states[-1]
    theta = s_lo[2]
    speed = float(np.hypot(s_lo[3], s_lo[4]))
    delta = rm.state_heading(angle_from_direction((s_lo[3], s_lo[4])), theta)
    right = rm.stance_trajectory(speed, delta, theta, s_lo[5], gait.beta_td, gait.omega, "right")
    t1 = left.t[-1]
    st_r = right.states.copy()
    st_r[:, 0] += s_lo[0]
    st_r[:, 1] += s_lo[1]
    S = np.vstack([left.states, st_r[1:]])
    F = np.vstack([left.force, right.force[1:]])
    t = np.concatenate([left.t, t1 + right.t[1:]])
    return Stride(t, S[:, 0], S[:, 1], S[:, 2], S[:, 5], S[:, 3], S[:, 4], F[:, 0], F[:, 1], float(t1), float(t[-1]))
