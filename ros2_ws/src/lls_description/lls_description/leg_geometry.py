"""The robot's leg kinematics (paper II-B, II-C), as its design file gives them."""
from __future__ import annotations

import functools
import math
from dataclasses import dataclass
from typing import Optional

from lls_description.robot_file import robot_sections


@dataclass(frozen=True)
class LegGeometry:
    """The legs' kinematics [m]: rest_length l0 (crank at pi/2), crank_length l_dev of eq. (1),
    rod_length of the crank-slider; hip_fore_aft, hip_lateral: the hip (COP) in the body frame,
    REP-103 (x forward, y left), the left hip at (hip_fore_aft, +hip_lateral).

    Every field is given: the robot's values come from its design file, :meth:`of_robot`.
    """

    rest_length: float
    crank_length: float
    rod_length: float
    hip_fore_aft: float
    hip_lateral: float

    def __post_init__(self) -> None:
        for name in ("rest_length", "crank_length", "rod_length", "hip_fore_aft", "hip_lateral"):
            value = getattr(self, name)
            if not math.isfinite(value):
                raise ValueError(f"LegGeometry.{name} must be finite, got {value!r}")
        if not 0.0 < self.crank_length < self.rod_length < self.rest_length:
            raise ValueError(f"LegGeometry needs 0 < crank_length ({self.crank_length}) < rod_length "
                             f"({self.rod_length}) < rest_length ({self.rest_length}) m")

    @classmethod
    def of_robot(cls, path: Optional[str] = None, variant: Optional[str] = None) -> "LegGeometry":
        """The geometry of the design at ``path`` ('' or None: the packaged robot.yaml), or of its ``variant``."""
        if not path:
            return _packaged(variant)
        return cls._read(path, variant)

    @classmethod
    def _read(cls, path: Optional[str], variant: Optional[str]) -> "LegGeometry":
        sections = robot_sections(path, variant)
        leg, hips = sections['leg'], sections['hips']
        return cls(float(leg['rest_length']), float(leg['crank_length']), float(leg['rod_length']),
                   float(hips['fore_aft']), float(hips['lateral']))


@functools.lru_cache(maxsize=4)
def _packaged(variant: Optional[str]) -> LegGeometry:
    """The packaged design's geometry, read once per variant: every dataclass that defaults a length to it
    (ServoConfig, LLSParams, LegParams, HipParams) asks again at each construction."""
    return LegGeometry._read(None, variant)
