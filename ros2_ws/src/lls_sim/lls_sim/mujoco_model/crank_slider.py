"""Closed-form kinematics of the leg's crank-slider (paper II-B, Fig. 3, eq. 1).

The crank (length r = l_dev) turns about a pivot on the leg axis; a rod of
length L joins the crank pin to the slider, which moves along the leg axis.
With the crank angle ``alpha`` measured from the leg axis (pointing towards
the foot), the slider pin sits at

    s(alpha) = r cos(alpha) + sqrt(L^2 - r^2 sin^2(alpha))

from the crank pivot.  The crank angle of :mod:`lls_control.conventions` is
``alpha = phase + pi/2`` where ``phase`` is the argument of the sine in
eq. (1); so the rest length of the leg is

    l(alpha) = l0 + s(alpha) - s(pi/2) = l0 + r cos(alpha) + [sqrt(L^2 - r^2 sin^2 alpha) - sqrt(L^2 - r^2)]

i.e. eq. (1), l = l0 - r sin(phase), plus the finite-rod correction in
brackets (zero at alpha = +-pi/2, L - sqrt(L^2 - r^2) ~ +r^2/(2L) at alpha = 0, pi).
The MuJoCo model does not use these formulas: its slider position comes out
of the rod's loop-closure constraint, and the tests compare the two.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class CrankSlider:
    """Crank length r (= l_dev) and rod length L > r, both in metres."""

    crank_length: float
    rod_length: float

    def __post_init__(self) -> None:
        if not (self.crank_length > 0.0 and math.isfinite(self.crank_length)):
            raise ValueError(f"crank_length = {self.crank_length!r} must be a finite number > 0 m")
        if not (self.rod_length > self.crank_length and math.isfinite(self.rod_length)):
            raise ValueError(
                f"rod_length = {self.rod_length!r} must be > crank_length = {self.crank_length} m")

    def _root(self, alpha):
        r, L = self.crank_length, self.rod_length
        return np.sqrt(L * L - (r * np.sin(alpha)) ** 2)

    def slider_position(self, alpha):
        """s(alpha): crank pivot -> slider pin along the leg axis [m]."""
        return self.crank_length * np.cos(alpha) + self._root(alpha)

    def slider_velocity(self, alpha, alpha_dot):
        """ds/dt = (ds/dalpha) * alpha_dot [m/s]."""
        return self.transmission_ratio(alpha) * alpha_dot

    def transmission_ratio(self, alpha):
        """ds/dalpha [m/rad]; a crank torque tau balances an axial force F = -tau / (ds/dalpha)."""
        r = self.crank_length
        return -r * np.sin(alpha) - (r * r * np.sin(alpha) * np.cos(alpha)) / self._root(alpha)

    def rod_angle(self, alpha):
        """Rod direction relative to the leg axis, measured like alpha [rad]."""
        return -np.arcsin(self.crank_length * np.sin(alpha) / self.rod_length)

    def rest_length(self, alpha, l0: float):
        """Uncompressed leg length from the hip for a crank angle alpha [m] (see module docstring)."""
        return l0 + self.slider_position(alpha) - self.slider_position(math.pi / 2.0)

    def crank_torque_for_axial_force(self, alpha, axial_force):
        """Static crank torque that holds an axial compressive force on the slider [N m].

        The leg pushes the slider back towards the crank with ``axial_force``
        (> 0 in compression); virtual work gives tau = F * ds/dalpha.
        """
        return axial_force * self.transmission_ratio(alpha)
