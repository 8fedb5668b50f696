"""teleop_twist_keyboard's key map, as a pure core: keys in, the Twist to publish out.

The keys and the speed steps are those of ros-teleop/teleop_twist_keyboard
(ROS 2), so a user's fingers and scripts work with either::

       u    i    o         i / , : forward / back          q / z : both scales x1.1 / x0.9
       j    k    l         j / l : turn left / right        w / x : the speed's only
       m    ,    .         u o m . : forward or back and turning   e / c : the turn's only
    anything else: stop (k)

A Twist is linear.x = x * speed [m/s] and angular.z = th * turn [rad/s]
(REP-103: + counter-clockwise). The robot runs only forwards (0.6-1.4 m/s):
its planner clamps a back or zero speed to 0.6 m/s with a warning, and the
yaw rate to its range (lls_control.yaw_rate_command).
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Optional

#: key -> (x, y, z, th) of teleop_twist_keyboard's moveBindings (the holonomic shift keys included)
MOVE_BINDINGS = {
    'i': (1, 0, 0, 0), 'o': (1, 0, 0, -1), 'j': (0, 0, 0, 1), 'l': (0, 0, 0, -1), 'u': (1, 0, 0, 1),
    ',': (-1, 0, 0, 0), '.': (-1, 0, 0, 1), 'm': (-1, 0, 0, -1),
    'O': (1, -1, 0, 0), 'I': (1, 0, 0, 0), 'J': (0, 1, 0, 0), 'L': (0, -1, 0, 0), 'U': (1, 1, 0, 0),
    '<': (-1, 0, 0, 0), '>': (-1, -1, 0, 0), 'M': (-1, 1, 0, 0), 't': (0, 0, 1, 0), 'b': (0, 0, -1, 0),
}
#: key -> (speed factor, turn factor) of its speedBindings
SPEED_BINDINGS = {'q': (1.1, 1.1), 'z': (0.9, 0.9), 'w': (1.1, 1.0), 'x': (0.9, 1.0), 'e': (1.0, 1.1),
                  'c': (1.0, 0.9)}
CTRL_C = '\x03'


@dataclass(frozen=True)
class TwistCommand:
    """linear (x, y, z) [m/s] and angular z [rad/s] to publish."""

    linear_x: float
    linear_y: float
    linear_z: float
    angular_z: float


class TeleopKeys:
    """The keyboard's state: the direction last chosen and the two scales."""

    def __init__(self, speed: float = 1.0, turn: float = 0.5):
        self.speed, self.turn = float(speed), float(turn)
        self.x = self.y = self.z = self.th = 0

    def on_key(self, key: str) -> Optional[TwistCommand]:
        """A key pressed: the Twist to publish (None for Ctrl-C: quit)."""
        if key == CTRL_C:
            return None
        if key in MOVE_BINDINGS:
            self.x, self.y, self.z, self.th = MOVE_BINDINGS[key]
        elif key in SPEED_BINDINGS:
            fs, ft = SPEED_BINDINGS[key]
            self.speed, self.turn = self.speed * fs, self.turn * ft
        else:                                   # anything else: stop
            self.x = self.y = self.z = self.th = 0
        return self.twist()

    def twist(self) -> TwistCommand:
        return TwistCommand(self.x * self.speed, self.y * self.speed, self.z * self.speed, self.th * self.turn)

    def status(self) -> str:
        """teleop_twist_keyboard's line after a speed key."""
        return f'currently:\tspeed {self.speed}\tturn {self.turn} '
