"""Crank motor control of one leg (paper III-A, eq. 1).

Stance: the crank is held at constant angular velocity omega from the
touch-down crank angle, so the rest length follows eq. (1)
(:mod:`lls_control.crank_trajectory`); the crank angle is the eq. (1) phase
plus pi/2 (:data:`lls_control.conventions.CRANK_ANGLE_AT_TD`).  "Energy
addition is controlled by applying torque to the crank to maintain a
constant angular velocity during stance": a stiff PD on that reference.

Swing: the crank is reset to the touch-down angle, turning forwards only:
the target is the first angle congruent to the touch-down crank angle
(mod 2 pi) at least omega * T_reset / 3 ahead of the lift-off angle (so the
cubic below is monotone: the crank never turns backwards).  The reference is a cubic
(Hermite) from the lift-off angle and rate omega to the target with rate
omega, lasting ``reset_fraction`` of the predicted swing (the last measured
stance duration); if the touch-down is late the crank keeps turning at
omega past the target.  At touch-down the stance reference starts from the
swing reference (no jump), so a touch-down that is early or late by dt
shifts the eq. (1) phase by omega dt.  The crank speed is continuous at lift-off
and touch-down: the motor turns the crank at nearly constant speed all the
time (stopping and restarting it would cost a torque spike of the rotor's
reflected inertia).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

from lls_control.contact_events import EventKind, LegEvent
from lls_control.conventions import CRANK_ANGLE_AT_TD
from lls_control.crank_trajectory import CrankProfile, crank_angle
from lls_control.impedance import JointImpedance

TWO_PI = 2.0 * math.pi


@dataclass(frozen=True)
class CrankGains:
    """PD gains of the crank joint [N m/rad, N m s/rad] and the swing reset timing.

    ``reset_fraction`` in (0, 1]: fraction of the predicted swing duration in
    which the reset is completed; ``min_reset_time`` [s] > 0 bounds the reset speed.
    """

    kp: float = 6.0
    kd: float = 0.12
    reset_fraction: float = 0.95
    min_reset_time: float = 0.04
    #: "hermite": cubic with rate omega at both ends (continuous crank speed);
    #: "ramp_hold": constant speed to the target, then held until touch-down.
    reset_profile: str = "ramp_hold"
    #: Predict the swing from the measured stances (True) or keep the gait's step period;
    #: the prediction is an exponential average with weight ``stance_time_weight`` in (0, 1].
    adapt_stance_time: bool = True
    stance_time_weight: float = 0.5

    def __post_init__(self) -> None:
        if not (self.kp > 0.0 and math.isfinite(self.kp)):
            raise ValueError(f"CrankGains.kp must be a finite number > 0 N m/rad, got {self.kp!r}")
        if not (self.kd >= 0.0 and math.isfinite(self.kd)):
            raise ValueError(f"CrankGains.kd must be a finite number >= 0 N m s/rad, got {self.kd!r}")
        if not (0.0 < self.reset_fraction <= 1.0):
            raise ValueError(f"CrankGains.reset_fraction must be in (0, 1], got {self.reset_fraction!r}")
        if self.reset_profile not in ("hermite", "ramp_hold"):
            raise ValueError(f"CrankGains.reset_profile must be 'hermite' or 'ramp_hold', got {self.reset_profile!r}")
        if not (0.0 < self.stance_time_weight <= 1.0):
            raise ValueError(f"CrankGains.stance_time_weight must be in (0, 1], got {self.stance_time_weight!r}")
        if not (self.min_reset_time > 0.0):
            raise ValueError(f"CrankGains.min_reset_time must be > 0 s, got {self.min_reset_time!r}")


def touchdown_crank_angle(profile: CrankProfile) -> float:
    """Crank-slider angle at touch-down: the eq. (1) phase at t = 0 plus pi/2 (conventions)."""
    return crank_angle(0.0, profile) + math.pi / 2.0


def next_touchdown_crank_angle(alpha: float, td_angle: float = CRANK_ANGLE_AT_TD,
                               tolerance: float = 0.05) -> float:
    """The first angle >= alpha - tolerance that is congruent to ``td_angle`` mod 2 pi."""
    k = math.ceil((alpha - tolerance - td_angle) / TWO_PI)
    return td_angle + k * TWO_PI


def hermite_reset(q0: float, q1: float, rate: float, duration: float, t: float) -> tuple[float, float]:
    """(angle, rate) of the cubic from (q0, rate) to (q1, rate) in ``duration``, then on at ``rate``."""
    if t >= duration:
        return q1 + rate * (t - duration), rate
    s = max(t, 0.0) / duration
    h00, h10, h01, h11 = 2 * s**3 - 3 * s**2 + 1, s**3 - 2 * s**2 + s, -2 * s**3 + 3 * s**2, s**3 - s**2
    d00, d10, d01, d11 = 6 * s**2 - 6 * s, 3 * s**2 - 4 * s + 1, -6 * s**2 + 6 * s, 3 * s**2 - 2 * s
    m = rate * duration
    q = h00 * q0 + h10 * m + h01 * q1 + h11 * m
    qd = (d00 * q0 + d10 * m + d01 * q1 + d11 * m) / duration
    return q, qd


class CrankController:
    """One leg's crank: eq. (1) in stance, reset in swing; outputs a :class:`JointImpedance`."""

    def __init__(self, side: str, profile: CrankProfile, expected_stance_time: float,
                 gains: CrankGains = CrankGains(), in_stance: bool = False,
                 start_time: float = 0.0, crank_angle_now: float = CRANK_ANGLE_AT_TD):
        if side not in ("left", "right"):
            raise ValueError(f"side must be 'left' or 'right', got {side!r}")
        if not expected_stance_time > 0.0:
            raise ValueError(f"expected_stance_time must be > 0 s, got {expected_stance_time!r}")
        self.side = side
        self.joint = f"{side}_crank"
        self.profile = profile
        self.gains = gains
        self.expected_stance_time = float(expected_stance_time)
        self.in_stance = in_stance
        if in_stance:
            self._start_stance(start_time, next_touchdown_crank_angle(
                crank_angle_now, touchdown_crank_angle(profile)))
        else:
            self._start_swing(start_time, crank_angle_now, crank_angle_now)

    def set_profile(self, profile: CrankProfile) -> None:
        """New omega / phase (e.g. a new gait-table speed); takes effect at the next touch-down."""
        self.profile = profile

    def _start_stance(self, time: float, alpha_td: float) -> None:
        self.in_stance = True
        self._t_td = time
        self._alpha_td = alpha_td

    def _start_swing(self, time: float, alpha_now: float, alpha_ref: float) -> None:
        self.in_stance = False
        self._t_lo = time
        self._alpha_lo = alpha_ref
        self._reset_time = max(self.gains.reset_fraction * self.expected_stance_time, self.gains.min_reset_time)
        # Monotone cubic (Fritsch-Carlson): the distance must be >= omega * T / 3, else one more turn.
        min_distance = self.profile.omega * self._reset_time / 3.0
        self._alpha_target = next_touchdown_crank_angle(alpha_ref + min_distance, touchdown_crank_angle(self.profile),
                                                        tolerance=0.0)

    def on_event(self, event: LegEvent, crank_angle_now: float) -> None:
        """Touch-down / lift-off of this leg (events of the other leg are ignored)."""
        if event.side != self.side:
            return
        if event.kind == EventKind.TOUCHDOWN and not self.in_stance:
            self._start_stance(event.time, self._alpha_target)
        elif event.kind == EventKind.LIFTOFF and self.in_stance:
            stance_time = event.time - self._t_td
            if self.gains.adapt_stance_time and stance_time > 0.02:
                w = self.gains.stance_time_weight
                self.expected_stance_time = w * stance_time + (1.0 - w) * self.expected_stance_time
            self._start_swing(event.time, crank_angle_now, self.reference(event.time)[0])

    def reference(self, time: float) -> tuple[float, float]:
        """(angle, rate) the crank should have at ``time``."""
        if self.in_stance:
            # eq. (1): the crank turns at omega from its touch-down angle (unwrapped).
            # crank_angle(t) - crank_angle(0) = omega t.
            omega = self.profile.omega
            return self._alpha_td + omega * (time - self._t_td), omega
        t = time - self._t_lo
        if self.gains.reset_profile == "ramp_hold":
            speed = (self._alpha_target - self._alpha_lo) / self._reset_time
            if t >= self._reset_time:
                return self._alpha_target, 0.0
            return self._alpha_lo + speed * t, speed
        return hermite_reset(self._alpha_lo, self._alpha_target, self.profile.omega, self._reset_time, t)

    def command(self, time: float) -> JointImpedance:
        q, qd = self.reference(time)
        return JointImpedance(self.joint, position=q, velocity=qd, kp=self.gains.kp, kd=self.gains.kd)
