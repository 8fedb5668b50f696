"""Perturbations of a running gait: what is pushed, how hard, and when in the stride.

Sizes are impulses, the same for both models:

* ``lateral`` [N s]: along the body's left axis (+y of base_link, REP-103); the COM velocity changes by
  size / m;
* ``yaw`` [N m s]: about +z; the yaw rate changes by size / I;
* ``speed`` [N s]: along the COM velocity (negative: backwards); the speed changes by size / m.

On the MuJoCo robot an impulse is a force (or torque) held for ``PUSH_DURATION``; ``phase`` in [0, 1)
is when it starts, as a fraction of the stride from a left touch-down. The rigid-body model takes
it at a touch-down (its return map goes from one to the next).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

KINDS = ("lateral", "yaw", "speed")
#: Sizes are drawn uniformly in [0, max] (speed: [-max, max]); the MuJoCo robot's 95 % limits are
#: well inside (docs/basin.md).
MAX_SIZE = {"lateral": 0.6, "yaw": 0.04, "speed": 0.4}
UNITS = {"lateral": "N s", "yaw": "N m s", "speed": "N s"}
PUSH_DURATION = 0.01


@dataclass(frozen=True)
class Perturbation:
    kind: str
    size: float
    phase: float

    def __post_init__(self) -> None:
        if self.kind not in KINDS:
            raise ValueError(f"perturbation kind must be one of {KINDS}, got {self.kind!r}")
        if not 0.0 <= self.phase < 1.0:
            raise ValueError(f"perturbation phase must be in [0, 1), got {self.phase!r}")

    @property
    def magnitude(self) -> float:
        """|size|: what the recovery probability is plotted against."""
        return abs(self.size)


def sample(kind: str, n: int, seed: int) -> list:
    """``n`` perturbations of ``kind``, sizes and phases uniform, reproducible from ``seed``."""
    rng = np.random.default_rng(seed)
    top = MAX_SIZE[kind]
    low = -top if kind == "speed" else 0.0
    sizes = rng.uniform(low, top, n)
    phases = rng.uniform(0.0, 1.0, n)
    return [Perturbation(kind, float(s), float(p)) for s, p in zip(sizes, phases)]
