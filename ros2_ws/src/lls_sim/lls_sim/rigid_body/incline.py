"""The running plane tilted: gravity's in-plane part for the rigid-body LLS (issue "Running on slopes").

The plane is tilted by ``alpha`` about a horizontal axis; its fall line is
the steepest direction. ``heading`` is the running direction (+y of the
paper frame W, lls_control.conventions) measured counter-clockwise from the
uphill fall line: 0 runs uphill, pi downhill, +-pi/2 across (traverse).
Gravity's part in the plane is ``m g sin(alpha)`` along the downhill fall
line, at the COM; its normal part ``m g cos(alpha)`` presses the robot onto
the plane and does nothing in the planar model.

In W the uphill direction is ``(sin heading, cos heading)``, so the in-plane
gravity acceleration is

    g_plane = -g sin(alpha) (sin heading, cos heading)

Along the fall line (heading 0 or pi) it is along y and the left and right
stances stay mirror images (x -> -x), which the return map uses; across it,
they are not.
"""
from __future__ import annotations

import argparse
import math
from dataclasses import dataclass

import numpy as np

#: standard gravity [m/s^2]
STANDARD_GRAVITY = 9.80665


@dataclass(frozen=True)
class Incline:
    """alpha [rad] in [-pi/2, pi/2]: the tilt of the running plane; heading [rad], finite: the running
    direction from the uphill fall line (CCW); g [m/s^2] > 0. alpha = 0 is level ground."""

    alpha: float = 0.0
    heading: float = 0.0
    g: float = STANDARD_GRAVITY

    def __post_init__(self) -> None:
        alpha, heading, g = (_number(self, name) for name in ("alpha", "heading", "g"))
        if not -math.pi / 2 <= alpha <= math.pi / 2:
            raise ValueError(f"Incline.alpha must be in [-pi/2, pi/2] rad ([-90, 90] deg), got {self.alpha!r}")
        if not math.isfinite(heading):
            raise ValueError(f"Incline.heading must be a finite angle [rad], got {self.heading!r}")
        if not (math.isfinite(g) and g > 0.0):
            raise ValueError(f"Incline.g must be > 0 m/s^2, got {self.g!r}")
        for name, value in (("alpha", alpha), ("heading", heading), ("g", g)):
            object.__setattr__(self, name, value)

    @classmethod
    def uphill(cls, alpha: float) -> "Incline":
        """Running up the fall line of a plane tilted by ``alpha`` [rad] (negative: downhill)."""
        return cls(alpha=alpha, heading=0.0)

    @property
    def level(self) -> bool:
        return self.alpha == 0.0

    @property
    def along_fall_line(self) -> bool:
        """True if the running direction is up or down the fall line (or the plane is level)."""
        return self.level or abs(math.sin(self.heading)) < 1e-12

    def plane_gravity(self) -> np.ndarray:
        """In-plane gravity acceleration (gx, gy) in the paper frame W [m/s^2]."""
        s = self.g * math.sin(self.alpha)
        return np.array([-s * math.sin(self.heading), -s * math.cos(self.heading)])

    def uphill_rate(self, velocity) -> float:
        """Rate of climb [m/s]: the height gained per second at W-frame ``velocity`` (vx, vy)."""
        gx, gy = self.plane_gravity()
        return -(gx * float(velocity[0]) + gy * float(velocity[1])) / self.g


def incline_deg_argument(text: str) -> float:
    """argparse type of an incline in degrees: a number in [-90, 90]."""
    x = float(text)
    if not (math.isfinite(x) and -90.0 <= x <= 90.0):
        raise argparse.ArgumentTypeError(f"must be in [-90, 90] deg, got {text!r}")
    return x


def _number(owner, name: str) -> float:
    value = getattr(owner, name)
    try:
        return float(value)
    except (TypeError, ValueError):
        raise ValueError(f"Incline.{name} must be a number, got {value!r}") from None


LEVEL = Incline()
