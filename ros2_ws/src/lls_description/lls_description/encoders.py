"""The motor-shaft encoders (the board's position sensors), as the design file gives them."""
from __future__ import annotations

from dataclasses import dataclass
from typing import Optional

from lls_description.robot_file import robot_sections


@dataclass(frozen=True)
class EncoderParams:
    """One motor-shaft encoder: counts per turn of one channel and the quadrature factor (4: both edges
    of both channels). The robot's values come from its design file, :meth:`of_robot`."""

    counts_per_turn: int
    quadrature: int

    def __post_init__(self) -> None:
        if self.counts_per_turn <= 0 or self.quadrature <= 0:
            raise ValueError(f"EncoderParams.counts_per_turn = {self.counts_per_turn} and quadrature = "
                             f"{self.quadrature} must be > 0")

    @property
    def counts_per_motor_turn(self) -> int:
        """Counts per turn of the motor shaft, as the board counts them."""
        return self.counts_per_turn * self.quadrature

    @classmethod
    def of_robot(cls, path: Optional[str] = None) -> "EncoderParams":
        """The encoders of the design at ``path`` ('' or None: the packaged robot.yaml)."""
        section = robot_sections(path)['encoders']
        return cls(int(section['counts_per_turn']), int(section['quadrature']))
