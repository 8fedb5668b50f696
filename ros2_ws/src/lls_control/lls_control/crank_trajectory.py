"""The actuated rest length of the leg during stance, eq. (1) of the paper.

    l(t) = l0 - l_dev * sin(omega * t + phase_td)                            (1)

t is the time since touch-down, ``omega`` the crank angular velocity (held
constant during stance by the crank motor) and ``phase_td`` the phase inside
the sine at touch-down.  The crank-slider has crank length l_dev; its crank
*angle* is ``omega * t + phase_td + pi/2`` (:func:`crank_angle` returns the
phase inside the sine, which is what eq. (1) uses).

Adopted phase: ``phase_td = lls_control.conventions.CRANK_PHASE_TD = 0``: the
paper's "phi = pi/2 at touch-down" is the crank angle (crank perpendicular to
the slider, slider at mid-stroke), so the leg touches down at l0, shortens
first (brake) and lengthens in the second half of stance (energy added).
The literal reading (pi/2 inside the sine, touch-down at l0 - l_dev) is
``phase_td = pi/2``; docs/rigid_body_model.md shows which reproduces Fig. 7.
All functions accept floats or numpy arrays for ``t_since_td``.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from lls_control.conventions import CRANK_PHASE_TD
from lls_control.validation import check_finite_fields


@dataclass(frozen=True)
class CrankProfile:
    """Parameters of eq. (1): l0 [m] > 0, 0 <= l_dev [m] < l0, omega [rad/s] >= 0, phase_td [rad]."""

    l0: float
    l_dev: float
    omega: float
    phase_td: float = CRANK_PHASE_TD

    def __post_init__(self) -> None:
        check_finite_fields(self, ("l0", "l_dev", "omega", "phase_td"))
        if self.l0 <= 0.0:
            raise ValueError(f"CrankProfile.l0 must be > 0 m, got {self.l0!r}")
        if not (0.0 <= self.l_dev < self.l0):
            raise ValueError(f"CrankProfile.l_dev must be in [0, l0={self.l0}) m, got {self.l_dev!r}")
        if self.omega < 0.0:
            raise ValueError(f"CrankProfile.omega must be >= 0 rad/s, got {self.omega!r}")


def rest_length_value(t, l0, l_dev, omega, phase_td):
    """Eq. (1) on plain numbers (or arrays): the single implementation, also compiled by numba
    in lls_sim.rigid_body.stance."""
    return l0 - l_dev * np.sin(omega * t + phase_td)


def rest_length_rate_value(t, l0, l_dev, omega, phase_td):
    """Time derivative of eq. (1) on plain numbers (or arrays)."""
    return -l_dev * omega * np.cos(omega * t + phase_td)


def crank_angle(t_since_td, profile: CrankProfile):
    """Phase inside the sine of eq. (1): omega * t + phase_td [rad]."""
    if isinstance(t_since_td, np.ndarray):
        return profile.omega * t_since_td.astype(float) + profile.phase_td
    return profile.omega * float(t_since_td) + profile.phase_td

def rest_length(t_since_td, profile: CrankProfile):
    """Eq. (1): l(t) = l0 - l_dev sin(omega t + phase_td) [m]."""
    t = t_since_td.astype(float) if isinstance(t_since_td, np.ndarray) else float(t_since_td)
    return rest_length_value(t, profile.l0, profile.l_dev, profile.omega, profile.phase_td)


def rest_length_rate(t_since_td, profile: CrankProfile):
    """d l / d t of eq. (1): -l_dev omega cos(omega t + phase_td) [m/s]."""
    t = t_since_td.astype(float) if isinstance(t_since_td, np.ndarray) else float(t_since_td)
    return rest_length_rate_value(t, profile.l0, profile.l_dev, profile.omega, profile.phase_td)
