"""Sweep of the five modelling conventions the paper leaves open, against the Fig. 7 gait.

Fig. 7 (beta_des = 1.04, Section IV-A parameters): (v, delta, theta,
theta_dot) = (1.025 m/s, 0.16 rad, -0.021 rad, -0.907 rad/s).  For every
combination we solve the periodic gait at (beta, delta) = (1.04, 0.16) and
compare (v, theta, theta_dot) with the paper within the issue's tolerances
(2 % in v, 0.01 rad in theta, 0.05 rad/s in theta_dot).
"""
from __future__ import annotations

import itertools
import math
from dataclasses import dataclass
from typing import Optional

from .params import SECTION_IV_A, LLSParams, ModelConventions
from .periodic_gait import NoPeriodicGait, PeriodicGait, find_periodic_gait
from .return_map import ReturnMap, StanceFailure

FIG7_BETA = 1.04
FIG7 = dict(v=1.025, delta=0.16, theta=-0.021, theta_dot=-0.907)
TOLERANCES = dict(v_rel=0.02, theta=0.01, theta_dot=0.05)


@dataclass(frozen=True)
class SweepRow:
    conventions: ModelConventions
    gait: Optional[PeriodicGait]
    error: str = ""

    @property
    def matches(self) -> bool:
        g = self.gait
        return g is not None and g.omega > 0 and fig7_match(g)


def fig7_match(g: PeriodicGait) -> bool:
    return (abs(g.v - FIG7["v"]) <= TOLERANCES["v_rel"] * FIG7["v"]
            and abs(g.theta - FIG7["theta"]) <= TOLERANCES["theta"]
            and abs(g.theta_dot - FIG7["theta_dot"]) <= TOLERANCES["theta_dot"])


def sweep_conventions(params: LLSParams = SECTION_IV_A) -> list[SweepRow]:
    rows = []
    for phase, damper, liftoff, frame, hip in itertools.product(
        (0.0, math.pi / 2), ("spring", "total"), ("total", "spring"), ("inertial", "body"), ("stance", "opposite")
    ):
        conv = ModelConventions(phase, damper, liftoff, frame, hip)
        try:
            g = find_periodic_gait(ReturnMap(params, conv), FIG7_BETA, FIG7["delta"])
            rows.append(SweepRow(conv, g))
        except (NoPeriodicGait, StanceFailure) as exc:
            rows.append(SweepRow(conv, None, str(exc)))
    return rows
