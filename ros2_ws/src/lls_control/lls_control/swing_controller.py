"""Hip motor control of one leg: free in stance, PD recirculation in swing (paper III-B).

"The touch-down angle was controlled by applying a torque to the hip through
a PD controller during flight to recirculate the leg to the prescribed
touch-down angle prior to the next stance phase."

Stance: the hip is free (zero impedance): the LLS leg is a pin joint at the
hip.  Swing: from the lift-off hip angle the reference moves to the target
hip angle of the :class:`~lls_control.leg_angle_planner.LegAnglePlanner` on a
minimum-jerk profile lasting ``recirculation_fraction`` of the predicted
swing (the last measured stance duration), then holds it; a PD tracks it,
with an optional inertia feed-forward.  A target that changes mid-swing is
picked up by re-planning from the current reference.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

from lls_control.contact_events import EventKind, LegEvent
from lls_control.impedance import JointImpedance


@dataclass(frozen=True)
class SwingGains:
    """Hip PD [N m/rad, N m s/rad], inertia feed-forward [kg m^2] and the recirculation timing.

    ``recirculation_fraction`` in (0, 1]: part of the predicted swing used to
    reach the target; ``min_recirculation_time`` [s] > 0 bounds the speed.
    """

    kp: float = 1.6
    kd: float = 0.03
    inertia_feedforward: float = 1.0e-4
    recirculation_fraction: float = 0.7
    min_recirculation_time: float = 0.04
    #: Predict the swing from the measured stances (True) or keep the gait's step period;
    #: the prediction is an exponential average with weight ``stance_time_weight`` in (0, 1].
    adapt_stance_time: bool = True
    stance_time_weight: float = 0.5

    def __post_init__(self) -> None:
        for name in ("kp", "kd", "inertia_feedforward"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value >= 0.0):
                raise ValueError(f"SwingGains.{name} must be a finite number >= 0, got {value!r}")
        if not (0.0 < self.stance_time_weight <= 1.0):
            raise ValueError(f"{type(self).__name__}.stance_time_weight must be in (0, 1], got {self.stance_time_weight!r}")
        if not self.kp > 0.0:
            raise ValueError(f"SwingGains.kp must be > 0 N m/rad, got {self.kp!r}")
        if not (0.0 < self.recirculation_fraction <= 1.0):
            raise ValueError(f"SwingGains.recirculation_fraction must be in (0, 1], got {self.recirculation_fraction!r}")
        if not self.min_recirculation_time > 0.0:
            raise ValueError(f"SwingGains.min_recirculation_time must be > 0 s, got {self.min_recirculation_time!r}")


def minimum_jerk(q0: float, q1: float, duration: float, t: float) -> tuple[float, float, float]:
    """(q, qd, qdd) of the minimum-jerk move from q0 to q1 in ``duration``, at time t (clamped)."""
    if t >= duration:
        return q1, 0.0, 0.0
    if t <= 0.0:
        return q0, 0.0, 0.0
    s = t / duration
    d = q1 - q0
    # 10 s^3 - 15 s^4 + 6 s^5 and its derivatives, in Horner form.
    pos = q0 + d * s * s * s * (10.0 + s * (-15.0 + 6.0 * s))
    vel = d * s * s * (30.0 + s * (-60.0 + 30.0 * s)) / duration
    acc = d * s * (60.0 + s * (-180.0 + 120.0 * s)) / (duration * duration)
    return pos, vel, acc


class SwingController:
    """One leg's hip: free in stance, recirculation to the planned touch-down hip angle in swing."""

    def __init__(self, side: str, target_hip_angle: float, expected_stance_time: float,
                 gains: SwingGains = SwingGains(), in_stance: bool = True,
                 start_time: float = 0.0, hip_angle_now: float = 0.0):
        if side not in ("left", "right"):
            raise ValueError(f"side must be 'left' or 'right', got {side!r}")
        if not expected_stance_time > 0.0:
            raise ValueError(f"expected_stance_time must be > 0 s, got {expected_stance_time!r}")
        self.side = side
        self.joint = f"{side}_hip"
        self.gains = gains
        self.expected_stance_time = float(expected_stance_time)
        self.target = float(target_hip_angle)
        self.in_stance = in_stance
        self._t_td = start_time
        if not in_stance:
            self._start_swing(start_time, hip_angle_now)

    def _duration(self) -> float:
        return max(self.gains.recirculation_fraction * self.expected_stance_time, self.gains.min_recirculation_time)

    def _start_swing(self, time: float, q_start: float) -> None:
        self.in_stance = False
        self._t0 = time
        self._q0 = q_start
        self._duration_now = self._duration()

    def set_target(self, hip_angle: float, time: float) -> None:
        """New touch-down hip angle; mid-swing the profile restarts from the current reference."""
        hip_angle = float(hip_angle)
        if not self.in_stance and hip_angle != self.target:
            q, _, _ = self.reference(time)
            elapsed = time - self._t0
            self._q0, self._t0 = q, time
            self._duration_now = max(self._duration_now - elapsed, self.gains.min_recirculation_time)
        self.target = hip_angle

    def on_event(self, event: LegEvent) -> None:
        if event.side != self.side:
            return
        if event.kind == EventKind.TOUCHDOWN:
            self.in_stance = True
            self._t_td = event.time
        elif event.kind == EventKind.LIFTOFF and self.in_stance:
            stance_time = event.time - self._t_td
            if self.gains.adapt_stance_time and stance_time > 0.02:
                w = self.gains.stance_time_weight
                self.expected_stance_time = w * stance_time + (1.0 - w) * self.expected_stance_time
            self._start_swing(event.time, event.hip_angle)

    def reference(self, time: float) -> tuple[float, float, float]:
        return minimum_jerk(self._q0, self.target, self._duration_now, time - self._t0)

    def command(self, time: float) -> JointImpedance:
        if self.in_stance:
            return JointImpedance.free(self.joint)
        q, qd, qdd = self.reference(time)
        return JointImpedance(self.joint, position=q, velocity=qd, effort=self.gains.inertia_feedforward * qdd,
                              kp=self.gains.kp, kd=self.gains.kd)
