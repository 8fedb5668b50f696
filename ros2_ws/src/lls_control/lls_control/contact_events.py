"""Touch-down / lift-off events of the foot contact switches, as the board reports them.

The board's servo (the firmware's, ``ros2_ws/src/lls_board/firmware/src/servo.c``;
:class:`lls_board.leg_servo.GaitServo` from Python) debounces each foot's
switch: a new state is accepted after :class:`DebounceParams` ``samples``
consecutive samples agree, and reported as a :class:`LegEvent` stamped with
the time and the hip angle of the *first* sample of the new state, so the
debounce delay does not bias the leg angles the leg-angle law uses; the
crank angle and the gyro's yaw of that sample go with it (the leg odometry's
inputs, lls_control.leg_odometry).  Steps are numbered: every touch-down
starts stance ``step_index + 1``; a lift-off carries the index of the stance
it ends.  Within one sample, lift-offs are reported before touch-downs (in
the LLS the next leg touches down the instant the last one lifts off).
"""
from __future__ import annotations

from dataclasses import dataclass
from enum import Enum
from typing import Optional


class EventKind(str, Enum):
    TOUCHDOWN = "touchdown"
    LIFTOFF = "liftoff"


@dataclass(frozen=True)
class LegEvent:
    """A debounced contact change of one foot.

    ``time`` [s], ``hip_angle`` and ``crank_angle`` [rad] (joint angles q of that
    leg, lls_control.conventions) and ``yaw`` [rad] (the board's integral of its
    yaw-rate gyro) at the first sample of the new state, None where not measured;
    ``step_index`` the stance started (touch-down) or ended (lift-off).
    """

    kind: EventKind
    side: str
    time: float
    hip_angle: float
    step_index: int
    crank_angle: Optional[float] = None
    yaw: Optional[float] = None


@dataclass(frozen=True)
class DebounceParams:
    """Consecutive samples (at the 1 kHz control rate) a new switch state must persist, >= 1."""

    samples: int = 2

    def __post_init__(self) -> None:
        if not isinstance(self.samples, int) or self.samples < 1:
            raise ValueError(f"DebounceParams.samples must be an integer >= 1, got {self.samples!r}")
