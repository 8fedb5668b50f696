"""``teleop_keyboard`` node: drive the robot from the terminal with teleop_twist_keyboard's keys.

``ros2 run lls_control teleop_keyboard`` (parameters ``speed`` [m/s], ``turn`` [rad/s])

Reads single key presses from its terminal (raw mode; stdin may also be a
pipe or a pty) and publishes ``/cmd_vel`` (geometry_msgs/TwistStamped, stamped
now, in ``base_link``) at each key,
from :class:`lls_control.teleop_keys.TeleopKeys`: the key map and speed steps
of ros-teleop/teleop_twist_keyboard, which is not on PyPI; on an apt Jazzy
install ``ros2 run teleop_twist_keyboard teleop_twist_keyboard --ros-args -p
stamped:=true`` drives the robot the same way. Ctrl-C publishes a stop and quits. Keys are polled every
``poll_period`` s by a timer (no thread).
"""
from __future__ import annotations

import os
import select
import sys
import termios
import tty

import rclpy
from geometry_msgs.msg import TwistStamped
from rclpy.clock import Clock, ClockType
from rclpy.node import Node

from lls_control.nodes.node_main import run_node
from lls_control.nodes.parameters import ParamSpec, declare_parameters
from lls_control.teleop_keys import TeleopKeys

BANNER = """
Reading from the keyboard and Publishing to TwistStamped!
---------------------------
Moving around:
   u    i    o
   j    k    l
   m    ,    .

q/z : increase/decrease max speeds by 10%
w/x : increase/decrease only linear speed by 10%
e/c : increase/decrease only angular speed by 10%

anything else : stop

CTRL-C to quit
"""

PARAMETERS = (
    ParamSpec('forward_speed', 1.0, 'forward speed of the i key [m/s] (the robot runs 0.6-1.4 m/s)', 0.0, 10.0),
    ParamSpec('turn', 0.5, 'yaw rate of the j / l keys [rad/s] (+ counter-clockwise)', 0.0, 10.0),
    ParamSpec('poll_period', 0.02, 'how often the terminal is read [s]', 0.001, 1.0),
)


def twist_msg(cmd, stamp) -> TwistStamped:
    """The /cmd_vel message of a key's command (None: the stop), stamped ``stamp``."""
    msg = TwistStamped()
    msg.header.stamp, msg.header.frame_id = stamp, 'base_link'
    if cmd is not None:
        t = msg.twist
        t.linear.x, t.linear.y, t.linear.z = cmd.linear_x, cmd.linear_y, cmd.linear_z
        t.angular.z = cmd.angular_z
    return msg


class TeleopKeyboardNode(Node):
    def __init__(self):
        super().__init__('teleop_keyboard')
        self.p = declare_parameters(self, PARAMETERS)
        self.keys = TeleopKeys(self.p['forward_speed'], self.p['turn'])
        self.pub = self.create_publisher(TwistStamped, 'cmd_vel', 10)
        self.done = False
        self.fd = sys.stdin.fileno()
        self.saved = termios.tcgetattr(self.fd) if os.isatty(self.fd) else None
        if self.saved is not None:
            tty.setraw(self.fd)
        print(BANNER.replace('\n', '\r\n'), end='\r\n', flush=True)
        self.create_timer(self.p['poll_period'], self.poll, clock=Clock(clock_type=ClockType.STEADY_TIME))

    def poll(self) -> None:
        while not self.done and select.select([self.fd], [], [], 0.0)[0]:
            data = os.read(self.fd, 1)
            if not data:                         # end of input: stop, as Ctrl-C
                self.quit()
                return
            cmd = self.keys.on_key(data.decode(errors='replace'))
            if cmd is None:
                self.quit()
                return
            self.pub.publish(twist_msg(cmd, self.get_clock().now().to_msg()))
            if data.decode(errors='replace') in 'qzwxec':
                print(self.keys.status(), end='\r\n', flush=True)

    def quit(self) -> None:
        """Publish a stop, give the terminal back and end the spin (the run's shutdown)."""
        self.pub.publish(twist_msg(None, self.get_clock().now().to_msg()))
        self.restore_terminal()
        self.done = True
        rclpy.try_shutdown()

    def restore_terminal(self) -> None:
        if self.saved is not None:
            termios.tcsetattr(self.fd, termios.TCSADRAIN, self.saved)
            self.saved = None

    def destroy_node(self) -> None:
        self.restore_terminal()
        super().destroy_node()


def main(args=None) -> int:
    return run_node(TeleopKeyboardNode, 'teleop_keyboard', args)
