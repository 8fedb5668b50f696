"""``leg_angle_planner`` node: the stride-level leg-angle law (eqs. 2-4).

``ros2 run lls_control leg_angle_planner --ros-args -p speed:=1.0``

Subscribes to ``/gait_events`` (lls_msgs_py/GaitEvent) and ``/cmd_vel``
(geometry_msgs/Twist, linear.x = commanded forward speed [m/s]). At every
event it feeds :class:`lls_control.leg_angle_planner.LegAnglePlanner`; each
new target goes out on ``/touchdown_targets`` (lls_msgs_py/TouchdownTarget,
transient-local) with the crank motion of eq. (1) for that stance. The
commanded speed is latched at each touch-down: beta_des^TD, beta_des^LO,
omega and the crank phase come from the gait table at that speed, so one
stance is planned from one speed. A step of the command is followed as a
ramp of at most ``max_speed_change`` per stance (an abrupt change of omega
and beta_des makes the robot stumble). At start one plan per leg (step 0) is
published from the gait at ``speed``.

Which beta^LO feeds which touch-down: see lls_control.leg_angle_planner
(parameter ``lo_source``).
"""
from __future__ import annotations

from geometry_msgs.msg import Twist
from rclpy.node import Node

from lls_control.contact_events import EventKind, LegEvent
from lls_control.gait_table import GaitTable
from lls_control.leg_angle_law import LegAngleGains, c3_coefficient
from lls_control.leg_angle_planner import LegAnglePlanner, LoSource, PlannerParams
from lls_control.nodes.conversions import LEG_OF_SIDE, SIDE_OF_LEG, ns_of, stamp_of
from lls_control.nodes.node_main import run_node
from lls_control.nodes.qos import EVENT_QOS, PLAN_QOS
from lls_control.nodes.parameters import ParameterError, ParamSpec, declare_parameters
from lls_msgs_py.msg import GaitEvent, TouchdownTarget

PARAMETERS = (
    ParamSpec('c1', LegAngleGains.c1, 'gain c1 of eq. (2) on the last touch-down angle', -1.0, 1.0),
    ParamSpec('c2', LegAngleGains.c2, 'gain c2 of eq. (2) on the last lift-off angle', -1.0, 1.0),
    ParamSpec('speed', 1.0, 'commanded forward speed until /cmd_vel says otherwise [m/s]', 0.0, 10.0),
    ParamSpec('gait_table', '', 'gait table CSV (speed -> gait); empty: the packaged one'),
    ParamSpec('lo_source', PlannerParams.lo_source.value, 'which stance\'s beta^LO feeds the next touch-down',
              choices=tuple(s.value for s in LoSource)),
    ParamSpec('max_speed_change', 0.01, 'largest change of the planned speed per stance [m/s]: '
              'a /cmd_vel step is followed as a ramp', 0.0001, 10.0),
    ParamSpec('beta_min', PlannerParams.beta_min, 'smallest touch-down angle the hip can reach [rad]',
              0.01, 1.56),
    ParamSpec('beta_max', PlannerParams.beta_max, 'largest touch-down angle the hip can reach [rad]',
              0.01, 1.56),
)

#: eq. (4) keeps c3 = 1 - c1 - (beta_des^LO/beta_des^TD) c2 positive, so eq. (2)
#: stays a weighted average of the angles, only where |c1 + c2| < 1.
C1_PLUS_C2_RANGE = (-0.99, 0.99)


class LegAnglePlannerNode(Node):
    def __init__(self):
        super().__init__('leg_angle_planner')
        self.p = declare_parameters(self, PARAMETERS)
        lo, hi = C1_PLUS_C2_RANGE
        if not lo <= self.p['c1'] + self.p['c2'] <= hi:
            raise ParameterError(
                f"parameters 'c1' + 'c2' = {self.p['c1'] + self.p['c2']:g} is out of range: "
                f"allowed [{lo:g}, {hi:g}] (where c3 of eq. (4) is defined and positive)")
        if self.p['beta_min'] >= self.p['beta_max']:
            raise ParameterError(f"parameter 'beta_min' = {self.p['beta_min']:g} must be below "
                                 f"'beta_max' = {self.p['beta_max']:g}")
        self.table = GaitTable.from_csv(self.p['gait_table']) if self.p['gait_table'] else GaitTable.default()
        self.commanded = self.p['speed']
        self.started = False
        self.gait = self.lookup(self.commanded, parameter='speed')
        self.gains = LegAngleGains(self.p['c1'], self.p['c2'])
        self.planner = LegAnglePlanner(
            self.gait.beta_des_td, self.gait.beta_des_lo,
            PlannerParams(self.gains, self.p['beta_min'], self.p['beta_max'], self.p['lo_source']))
        self.pub = self.create_publisher(TouchdownTarget, '/touchdown_targets', PLAN_QOS)
        self.create_subscription(GaitEvent, '/gait_events', self.on_event, EVENT_QOS)
        self.create_subscription(Twist, '/cmd_vel', self.on_cmd_vel, 10)
        for side in ('left', 'right'):
            self.pub.publish(self.target_msg(self.planner.target(side), stamp_of(0.0)))
        self.get_logger().info(
            f'speed {self.gait.speed:.3f} m/s: beta_des^TD={self.gait.beta_des_td:.4f} '
            f'beta_des^LO={self.gait.beta_des_lo:.4f} omega={self.gait.omega:.3f} rad/s, '
            f'c3={self.c3():.4f}')

    def lookup(self, speed: float, parameter: str = ''):
        lo, hi = self.table.speed_range
        if parameter and not lo <= speed <= hi:
            raise ParameterError(f"parameter '{parameter}' = {speed:g} m/s is out of range: "
                                 f"allowed [{lo:.3f}, {hi:.3f}] (the gait table)")
        return self.table.lookup(min(max(speed, lo), hi))

    def c3(self) -> float:
        return c3_coefficient(self.gains, self.gait.beta_des_td, self.gait.beta_des_lo)

    def on_cmd_vel(self, msg: Twist) -> None:
        speed = float(msg.linear.x)
        lo, hi = self.table.speed_range
        if not lo <= speed <= hi:
            self.get_logger().warning(f'/cmd_vel linear.x = {speed:.3f} m/s outside the gait table '
                                      f'[{lo:.3f}, {hi:.3f}]: clamped', throttle_duration_sec=2.0)
        if speed != self.commanded:
            self.get_logger().info(f'commanded speed {speed:.3f} m/s (from the next touch-down)')
        self.commanded = speed

    def follow_command(self) -> None:
        """At a touch-down: move the planned gait towards the command, at most one ramp step."""
        target = self.lookup(self.commanded).speed
        step = self.p['max_speed_change']
        speed = self.gait.speed + min(max(target - self.gait.speed, -step), step)
        if speed != self.gait.speed:
            self.gait = self.lookup(speed)
            self.planner.set_desired(self.gait.beta_des_td, self.gait.beta_des_lo)

    def on_event(self, msg: GaitEvent) -> None:
        side = SIDE_OF_LEG[msg.leg]
        kind = EventKind.TOUCHDOWN if msg.event == GaitEvent.TOUCHDOWN else EventKind.LIFTOFF
        if kind == EventKind.TOUCHDOWN:
            self.follow_command()
        if not self.started:
            # The first stance (step 0) began before the graph did: no touch-down event.
            self.started = True
            if kind == EventKind.LIFTOFF:
                self.planner.start(side, self.gait.beta_des_td, msg.step_index)
        target = self.planner.on_event(LegEvent(kind, side, ns_of(msg.header.stamp) * 1e-9,
                                                msg.hip_angle, msg.step_index))
        if target is not None:
            self.pub.publish(self.target_msg(target, msg.header.stamp))

    def target_msg(self, target, stamp) -> TouchdownTarget:
        msg = TouchdownTarget(
            leg=LEG_OF_SIDE[target.side], beta_target=target.beta, hip_target=target.hip_angle,
            beta_des_td=self.gait.beta_des_td, beta_des_lo=self.gait.beta_des_lo,
            c1=self.gains.c1, c2=self.gains.c2, c3=self.c3(), omega=self.gait.omega,
            crank_phase_td=self.gait.phase_td, stance_duration=self.gait.step_period,
            step_index=target.step_index)
        msg.header.stamp = stamp
        msg.header.frame_id = 'base_link'
        return msg


def main(args=None) -> int:
    return run_node(LegAnglePlannerNode, 'leg_angle_planner', args)


if __name__ == '__main__':
    raise SystemExit(main())
