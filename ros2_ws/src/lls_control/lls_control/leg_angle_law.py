"""The leg touch-down angle law of the paper, eqs. (2)-(4).

    beta_{n+1}^TD = c1 * beta_n^TD + c2 * beta_n^LO + c3 * beta_des^TD        (2)
    c3 = 1 - c1 - (beta_des^LO / beta_des^TD) * c2                           (4)

Eq. (3), c3 = 1 - c1 - c2, is the special case beta_des^LO = beta_des^TD of
the undamped symmetric gait.  With eq. (4) the periodic gait
(beta_n^TD, beta_n^LO) = (beta_des^TD, beta_des^LO) is a fixed point of (2)
for every (c1, c2).  Angles are those of :mod:`lls_control.conventions`
(beta_td from the body's forward axis, beta_lo from its rearward axis, both
in (0, pi/2)).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

from lls_control.conventions import check_leg_angle
from lls_control.knobs import knob
from lls_control.validation import check_finite_fields


@dataclass(frozen=True)
class LegAngleGains:
    """The two free coefficients (c1, c2) of eq. (2); the paper's choice is the default."""

    c1: float = knob(0.18, 'c1 of eq. (2), the weight of the last touch-down angle', -1.0, 1.0)
    c2: float = knob(-0.02, 'c2 of eq. (2), the weight of the last lift-off angle', -1.0, 1.0)

    def __post_init__(self) -> None:
        check_finite_fields(self, ("c1", "c2"))


def c3_coefficient(gains: LegAngleGains, beta_des_td: float, beta_des_lo: float) -> float:
    """Eq. (4): c3 = 1 - c1 - (beta_des^LO / beta_des^TD) c2."""
    td = check_leg_angle(beta_des_td, "beta_des_td")
    lo = check_leg_angle(beta_des_lo, "beta_des_lo")
    return 1.0 - gains.c1 - (lo / td) * gains.c2


def next_touchdown_angle(
    beta_td_n: float,
    beta_lo_n: float,
    beta_des_td: float,
    beta_des_lo: float,
    gains: LegAngleGains = LegAngleGains(),
) -> float:
    """Eq. (2) with c3 from eq. (4): the touch-down angle of the next stance.

    Inputs are not clipped: the result is the law's value (the caller decides
    whether it is reachable).  Raises ValueError if the desired angles are
    outside (0, pi/2); the measured angles only need to be finite.
    """
    for name, value in (("beta_td_n", beta_td_n), ("beta_lo_n", beta_lo_n)):
        if not math.isfinite(float(value)):
            raise ValueError(f"{name} must be finite, got {value!r}")
    c3 = c3_coefficient(gains, beta_des_td, beta_des_lo)
    return gains.c1 * float(beta_td_n) + gains.c2 * float(beta_lo_n) + c3 * float(beta_des_td)
