"""Parameter sets of the rigid-body LLS model (paper Table I and Section IV-A).

``LLSParams`` is the physical parameter set (SI); ``ModelConventions`` holds
the five modelling choices that the paper leaves open and that decide whether
Fig. 7 is reproduced (see docs/rigid_body_model.md).  The adopted
conventions are the defaults.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from typing import Literal

from lls_control.conventions import CRANK_PHASE_TD
from lls_description.leg_geometry import LegGeometry


def _check_finite(owner: str, name: str, value) -> float:
    try:
        x = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{owner}.{name} must be a number, got {value!r}") from None
    if not math.isfinite(x):
        raise ValueError(f"{owner}.{name} must be finite, got {value!r}")
    return x


def _check_positive(owner: str, name: str, value) -> float:
    x = _check_finite(owner, name, value)
    if x <= 0.0:
        raise ValueError(f"{owner}.{name} must be > 0, got {value!r}")
    return x


@dataclass(frozen=True)
class TableIColumn:
    """One column of the paper's Table I (body mass, inertia, rest leg length, stiffness, stride frequency)."""

    mass: float  # kg
    inertia: float  # kg m^2
    leg_length: float  # m
    stiffness: float  # N/m
    stride_frequency: float  # Hz (one stride = a left and a right stance)

    def __post_init__(self) -> None:
        for name in ("mass", "inertia", "leg_length", "stiffness", "stride_frequency"):
            _check_positive("TableIColumn", name, getattr(self, name))


#: Table I, "Cockroach Scale" column (Blaberus discoidalis).
COCKROACH_TABLE_I = TableIColumn(mass=0.0025, inertia=2.04e-7, leg_length=0.015, stiffness=3.5, stride_frequency=10.0)
#: Table I, "Robot Scale" column, as printed.
ROBOT_TABLE_I = TableIColumn(mass=1.5, inertia=8.7e-3, leg_length=0.126, stiffness=250.0, stride_frequency=3.44)


@dataclass(frozen=True)
class LLSParams:
    """Physical parameters of the actuated, damped rigid-body LLS model.

    m [kg], I [kg m^2] yaw inertia about the COM, k [N/m] leg stiffness,
    c [kg/s] leg damping, l0 [m] nominal rest length, l_dev [m] crank length
    (eq. 1 amplitude), d1 [m] lateral hip offset magnitude, d2 [m] fore-aft
    hip offset (negative = behind the COM).  Defaults: Section IV-A; the geometry (l0, l_dev, d1, d2)
    from the robot's design file (lls_description).
    """

    m: float = 1.5
    I: float = 0.00894
    k: float = 315.0
    c: float = 1.0
    l0: float = field(default_factory=lambda: LegGeometry.of_robot().rest_length)
    l_dev: float = field(default_factory=lambda: LegGeometry.of_robot().crank_length)
    d1: float = field(default_factory=lambda: LegGeometry.of_robot().hip_lateral)
    d2: float = field(default_factory=lambda: LegGeometry.of_robot().hip_fore_aft)

    def __post_init__(self) -> None:
        for name in ("m", "I", "k", "l0"):
            _check_positive("LLSParams", name, getattr(self, name))
        for name in ("c", "l_dev", "d1", "d2"):
            _check_finite("LLSParams", name, getattr(self, name))
        if self.c < 0.0:
            raise ValueError(f"LLSParams.c must be >= 0 kg/s, got {self.c!r}")
        if not (0.0 <= self.l_dev < self.l0):
            raise ValueError(f"LLSParams.l_dev must be in [0, l0={self.l0}) m, got {self.l_dev!r}")

    @property
    def conservative(self) -> bool:
        """True for the original LLS (no damping, no actuation): energy is conserved."""
        return self.c == 0.0 and self.l_dev == 0.0

    def with_(self, **changes) -> "LLSParams":
        return replace(self, **changes)


#: Section IV-A, the parameters of the paper's Figs. 6 and 7.
SECTION_IV_A = LLSParams()


def cockroach_conservative(d1: float = 0.0075, d2: float = -0.005) -> LLSParams:
    """Table I cockroach column as a conservative LLS (c = 0, l_dev = 0), COP (d1, d2) as in Fig. 4."""
    t = COCKROACH_TABLE_I
    return LLSParams(m=t.mass, I=t.inertia, k=t.stiffness, c=0.0, l0=t.leg_length, l_dev=0.0, d1=d1, d2=d2)


DamperOn = Literal["spring", "total"]
LiftoffOn = Literal["total", "spring", "claw"]
DeltaFrame = Literal["inertial", "body"]
HipSide = Literal["stance", "opposite"]


@dataclass(frozen=True)
class ModelConventions:
    """The five choices the paper leaves open (decided by the Fig. 7 sweep).

    crank_phase_td: phase inside the sine of eq. (1) at touch-down [rad].
    damper_on: 'spring' = the damper acts across the spring alone (rate
        L' - l'), 'total' = on the total leg-length rate L'.
    liftoff_on: stance ends at zero 'total' leg force or at zero 'spring' force; 'claw' (not one of
        the paper's open choices: the clawed foot of docs/slopes.md) holds tension too and is
        released at a planned lift-off angle (ReturnMap's release_angle).
    delta_frame: the heading delta is measured from the 'inertial' +y axis or
        from the 'body' axis.
    hip_side: the stance hip is on the 'stance' side (left hip for a left
        stance) or the 'opposite' side.
    """

    crank_phase_td: float = CRANK_PHASE_TD
    damper_on: DamperOn = "total"
    liftoff_on: LiftoffOn = "spring"
    delta_frame: DeltaFrame = "body"
    hip_side: HipSide = "stance"

    def __post_init__(self) -> None:
        _check_finite("ModelConventions", "crank_phase_td", self.crank_phase_td)
        for name, allowed in (
            ("damper_on", ("spring", "total")),
            ("liftoff_on", ("total", "spring", "claw")),
            ("delta_frame", ("inertial", "body")),
            ("hip_side", ("stance", "opposite")),
        ):
            if getattr(self, name) not in allowed:
                raise ValueError(f"ModelConventions.{name} must be one of {allowed}, got {getattr(self, name)!r}")


ADOPTED_CONVENTIONS = ModelConventions()
