"""The touch-down angle of the next stance, from the leg-angle law (paper III-B, eqs. 2-4).

    beta_{n+1}^TD = c1 beta_n^TD + c2 beta_n^LO + c3 beta_des^TD,   c3 from eq. (4)

Which stance's beta^LO feeds which touch-down
---------------------------------------------
In the LLS the next leg touches down the instant the last one lifts off, so
on the robot the leg of stance n+1 is already on the ground when beta_n^LO
is measured: eq. (2) cannot be applied literally.  Two causal readings are
offered (:class:`LoSource`):

* ``PREVIOUS_STANCE`` (default): at the transition that ends stance n-1 (leg
  A lifts off) and starts stance n (leg B touches down), the target of leg
  A's *next* touch-down, stance n+1, is

      beta_{n+1}^TD = c1 beta_n^TD + c2 beta_{n-1}^LO + c3 beta_des^TD

  i.e. eq. (2) with the touch-down term exact (the dominant one, c1 = 0.18)
  and the lift-off term one stance old (c2 = -0.02).  Both angles are
  measured at that very transition, and leg A has the whole of stance n to
  recirculate.
* ``SAME_LEG``: at the lift-off of stance n (leg A), leg A's next touch-down
  (stance n+2) uses stance n's own beta^TD and beta^LO.

Both keep the periodic gait (beta_des^TD, beta_des^LO) a fixed point.  The
rigid-body analysis (lls_sim.rigid_body) applies eq. (2) literally, which its
massless legs allow.  Angles are those of :mod:`lls_control.conventions`
(each leg's beta measured on its own side, so left and right mix freely).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from enum import Enum
from typing import Optional

from lls_control.contact_events import EventKind, LegEvent
from lls_control.conventions import hip_angle_to_leg_angle, leg_angle_to_hip_angle, other_side, side_sign
from lls_control.knobs import knob
from lls_control.leg_angle_law import LegAngleGains, next_touchdown_angle


class LoSource(str, Enum):
    PREVIOUS_STANCE = "previous_stance"
    SAME_LEG = "same_leg"


@dataclass(frozen=True)
class GainSchedule:
    """(c1, c2) of eq. (2) by the robot speed the gait is for: ``slow`` up to ``slow_speed``, ``fast``
    from ``fast_speed`` [m/s], linear between.

    The defaults were measured on the MuJoCo robot (docs/speed_range.md): (0.6, 0.3) holds the slow
    gaits (0.6 m/s ran 60 s; (0.7, 0.2) and the paper's (0.18, -0.02) did not), (0.5, 0.1)
    recovers a lateral push at 1.0 m/s within 10 strides ((0.6, 0.3) took over 20), and neither
    the paper's gains (stable there only from 1.1 m/s with the speed loop) nor one pair did both.
    """

    slow: LegAngleGains = LegAngleGains(0.6, 0.3)
    fast: LegAngleGains = LegAngleGains(0.5, 0.1)
    slow_speed: float = knob(0.8, 'robot speed up to which the slow gains hold [m/s]', 0.01, 10.0)
    fast_speed: float = knob(1.0, 'robot speed from which the fast gains hold [m/s]', 0.01, 10.0)

    def __post_init__(self) -> None:
        if not (math.isfinite(self.slow_speed) and math.isfinite(self.fast_speed)
                and 0.0 < self.slow_speed < self.fast_speed):
            raise ValueError(f"GainSchedule needs 0 < slow_speed < fast_speed, got {self.slow_speed!r}, "
                             f"{self.fast_speed!r} m/s")

    def at(self, speed: float) -> LegAngleGains:
        """The gains at robot speed ``speed`` [m/s]."""
        w = min(max((float(speed) - self.slow_speed) / (self.fast_speed - self.slow_speed), 0.0), 1.0)
        a, b = self.slow, self.fast
        return LegAngleGains(a.c1 + w * (b.c1 - a.c1), a.c2 + w * (b.c2 - a.c2))


@dataclass(frozen=True)
class PlannerParams:
    """Gains of eq. (2) and the reachable range of touch-down angles [rad] (targets are clipped).

    ``gains`` are used as they are when ``schedule`` is None (e.g. the paper's (0.18, -0.02), the
    default); with a :class:`GainSchedule` the gait planner sets them from it at every touch-down.
    """

    gains: LegAngleGains = field(default_factory=LegAngleGains)
    schedule: Optional[GainSchedule] = None
    beta_min: float = 0.6
    beta_max: float = 1.45
    lo_source: LoSource = LoSource.PREVIOUS_STANCE

    def __post_init__(self) -> None:
        if not (0.0 < self.beta_min < self.beta_max < math.pi / 2):
            raise ValueError(f"PlannerParams.beta_min = {self.beta_min}, beta_max = {self.beta_max} must "
                             f"satisfy 0 < beta_min < beta_max < pi/2")
        object.__setattr__(self, "lo_source", LoSource(self.lo_source))


@dataclass(frozen=True)
class TouchdownTarget:
    """The planned touch-down of ``side``: leg angle beta [rad] and hip joint angle [rad]."""

    side: str
    beta: float
    hip_angle: float
    step_index: int


class LegAnglePlanner:
    """Applies eq. (2)+(4) at each contact event and holds each leg's next touch-down target."""

    def __init__(self, beta_des_td: float, beta_des_lo: float, params: PlannerParams = PlannerParams()):
        self.params = params
        #: heading steering u [rad]: added to the left leg's targets, taken from the right's
        #: (lls_control.heading_hold)
        self.steering = 0.0
        self.set_desired(beta_des_td, beta_des_lo)
        self._targets = {s: self._target(s, beta_des_td, 0) for s in ("left", "right")}
        self._last_td: Optional[float] = None
        self._last_lo: Optional[float] = None
        self._stance_td: dict = {}
        self.history: list[tuple[int, str, float, float]] = []  # (step, side, beta_td, beta_lo)

    def start(self, side: str, beta_td: float, step_index: int = 0) -> None:
        """Declare the stance under way at start-up (it had no touch-down event).

        The lift-off before it is taken to be the desired one, beta_des^LO.
        """
        self._last_td = float(beta_td)
        self._last_lo = self.beta_des_lo
        self._stance_td[side] = (float(beta_td), int(step_index))

    def set_desired(self, beta_des_td: float, beta_des_lo: float) -> None:
        """New desired angles (e.g. from the gait table at a new speed)."""
        self.beta_des_td = float(beta_des_td)
        self.beta_des_lo = float(beta_des_lo)

    @property
    def last_liftoff(self) -> Optional[float]:
        """The last lift-off angle beta^LO [rad] seen (None before the first)."""
        return self._last_lo

    def clip(self, beta: float) -> float:
        """``beta`` [rad] within the reachable touch-down angles [beta_min, beta_max]."""
        return min(max(beta, self.params.beta_min), self.params.beta_max)

    def _target(self, side: str, beta: float, step_index: int) -> TouchdownTarget:
        b = self.clip(beta + side_sign(side) * self.steering)
        return TouchdownTarget(side, b, leg_angle_to_hip_angle(b, side, "td"), step_index)

    def _law(self, beta_td: float, beta_lo: float) -> float:
        return next_touchdown_angle(beta_td, beta_lo, self.beta_des_td, self.beta_des_lo, self.params.gains)

    def target(self, side: str) -> TouchdownTarget:
        return self._targets[side]

    def on_event(self, event: LegEvent) -> Optional[TouchdownTarget]:
        """Update with a contact event; returns a new target if this event produced one."""
        if event.kind == EventKind.TOUCHDOWN:
            beta_td = hip_angle_to_leg_angle(event.hip_angle, event.side, "td")
            self._last_td = beta_td
            self._stance_td[event.side] = (beta_td, event.step_index)
            if self.params.lo_source == LoSource.PREVIOUS_STANCE and self._last_lo is not None:
                swing = other_side(event.side)
                new = self._target(swing, self._law(beta_td, self._last_lo), event.step_index + 1)
                self._targets[swing] = new
                return new
            return None
        beta_lo = hip_angle_to_leg_angle(event.hip_angle, event.side, "lo")
        self._last_lo = beta_lo
        td = self._stance_td.get(event.side)
        if td is not None:
            self.history.append((td[1], event.side, td[0], beta_lo))
        if self.params.lo_source == LoSource.SAME_LEG and td is not None:
            new = self._target(event.side, self._law(td[0], beta_lo), event.step_index + 2)
            self._targets[event.side] = new
            return new
        return None
