"""``leg_angle_planner`` node: the stride-level leg-angle law (eqs. 2-4).

``ros2 run lls_control leg_angle_planner --ros-args -p speed:=1.0``

Subscribes to ``/foot_contact`` (lls_msgs_py/FootContact: the board's
debounced contact changes, straight from the bridge, so that a touch-down is
one DDS hop from its plans; contact_detector turns the same changes into
``/gait_events`` for the observers) and ``/cmd_vel``
(geometry_msgs/TwistStamped, twist.linear.x = commanded forward speed [m/s],
twist.angular.z = commanded yaw rate [rad/s], + counter-clockwise, REP-103;
stamped, as ros2_controllers' Jazzy controllers take it). At every
event it feeds its pure core, :class:`lls_control.gait_planner.GaitPlanner`
(the leg-angle law of :mod:`lls_control.leg_angle_planner`); each
new target goes out on ``/touchdown_targets`` (lls_msgs_py/TouchdownTarget,
transient-local) with the crank motion of eq. (1) for that stance. The
commanded speed is latched at each touch-down: beta_des^TD, beta_des^LO,
omega and the crank phase come from the gait table at that speed, so one
stance is planned from one speed. A step of the command starts a
transition (``transition.*``, lls_control.speed_transition: the leg angles
of the gait at the robot's speed, or ahead of it when slowing into the slow
gaits, the crank ahead of it, then the command's gait), after a planned
brake of three stances for a step down (``brake.*``, lls_control.brake_plan);
small changes are
followed as a ramp of the gait's speed per stance (``ramp.*``, lls_control.speed_ramp:
moving the whole gait faster makes the robot stumble). At start one plan per
leg (step 0) is published from the gait at ``speed``.

Speed loop (lls_control.speed_regulator): the gait-table speed is the
command times a ratio learnt per stance from the planner's own leg odometry
(lls_control.leg_odometry, on the same events' hip and crank angles and the
board's gyro yaw). A command outside [speed_loop.low, speed_loop.high] is clamped, with
one warning per episode that names the range; a NaN or infinite one is
rejected, counted and logged, and the last speed kept.

Yaw rate (lls_control.yaw_rate_command): latched at each touch-down like the
speed, followed at most ``max_yaw_acceleration``; the heading hold's reference
moves at it and the legs get the turn's feed-forward steer (the rigid-body
model's turning gaits). It is clamped to the range the robot tracked at the
commanded speed (lls_control/data/turning_limits.csv), with one warning per
episode. A command with a NaN or infinite field is refused whole, counted and
logged: both commands keep their last value. Without a gyro the turn runs
open loop on the feed-forward.

Which beta^LO feeds which touch-down: see lls_control.leg_angle_planner
(parameter ``lo_source``).

Climbing (``climb_feedback``: ``packaged`` or a JSON file of ``lls_sim_run
identify-climb``): the planner runs the climb's stride feedback of
``climb_incline`` for the crank of ``crank_length`` (lls_control.climb_feedback):
its gait, both inputs of each stance from the odometry and the gyro, and the
stance hip's yaw hold in each plan; the speed command is then not used.

Lockstep with the path follower (``cmd_vel.await_answer``, lls_control.command_gate):
each touch-down after a closed stance is planned only once the /cmd_vel
stamped with that stance's /odom has come (at most ``cmd_vel.timeout`` of
wall time), so a course runs the same twice. Never on the robot.

Parameters: every one but the robot's (``robot``, ``climbing_design``) is a
knob of :class:`lls_control.planner_config.PlannerConfig`, named by its path
(``transition.lead_up``), with its range and meaning where the field is
declared. The expert's groups (``schedule``, ``speed_loop``, ``ramp``,
``transition``, ``brake``) ship as the profile ``config/gait_tuning.yaml``
(``--params-file``). A combination a group refuses stops the node naming the
group.

Tunable while it runs (``ros2 param set /leg_angle_planner gains.c1 0.1``):
``gains.c1``, ``gains.c2`` (with ``gain_schedule`` false), ``speed_loop.ki``,
``heading.gain`` and ``heading.integral_gain``, each checked against its range
(and c1 + c2 against eq. (4)'s), from the next touch-down. The rest is
read-only.
"""
from __future__ import annotations

import math

from geometry_msgs.msg import TwistStamped
from rclpy.clock import Clock, ClockType
from rclpy.node import Node

from lls_control.brake_plan import BrakePlanTable
from lls_control.climb_feedback import load_feedback
from lls_control.command_gate import CommandGate
from lls_control.gait_planner import GaitPlanner
from lls_control.gait_table import GaitTable
from lls_control.leg_angle_law import LegAngleGains
from lls_control.planner_config import TUNABLE, TUNING_GROUPS, PlannerConfig
from lls_control.speed_regulator import CommandOutcome
from lls_control.nodes.conversions import leg_event_of_contact, ns_of, stamp_of, touchdown_target_msg
from lls_control.nodes.leg_geometry_params import GEOMETRY_PARAMETERS, leg_geometry
from lls_control.nodes.nested_parameters import build, parameter_specs
from lls_control.nodes.node_main import run_node
from lls_control.nodes.qos import EVENT_QOS, PLAN_QOS
from lls_control.nodes.parameters import LiveTuning, ParameterError, declare_parameters, enable_live_tuning
from lls_msgs_py.msg import FootContact, TouchdownTarget

#: the defaults; every parameter but the robot's geometry is a knob of it, named by its path
DEFAULTS = PlannerConfig()
PARAMETERS = parameter_specs(DEFAULTS, TUNABLE) + GEOMETRY_PARAMETERS
#: the expert's profile of this node (scripts/write_node_configs.py writes config/gait_tuning.yaml)
PROFILES = {'gait_tuning': TUNING_GROUPS}


class LegAnglePlannerNode(Node):
    def __init__(self):
        super().__init__('leg_angle_planner')
        self.p = declare_parameters(self, PARAMETERS)
        config = build(DEFAULTS, self.p)
        table = GaitTable.from_csv(config.gait_table) if config.gait_table else GaitTable.default()
        climb = self._climb(config)
        if climb is None:
            self._check_speed_in(table, config.speed)
            self.planner = GaitPlanner.at_speed(table, config.speed, config.planner_params(), config.ramp,
                                                config.speed_loop, leg_geometry(self.p), config.heading,
                                                config.transition, self._brake_plans(config), config.brake)
            self.planner.yaw_rate = config.yaw_rate_command()
            self.planner.command_yaw_rate(config.yaw_rate)
        else:
            self.planner = GaitPlanner(climb.gait(), config.planner_params(), None, config.ramp, config.speed_loop,
                                       leg_geometry(self.p), heading=config.heading, climb=climb)
            self.get_logger().info(f"climbing {math.degrees(climb.incline):g} deg: the climb's stride feedback "
                                   f"and the stance yaw hold (kp {climb.yaw_hold.kp:g}, kd {climb.yaw_hold.kd:g})")
        self.clamping = False
        self.clamping_yaw_rate = False
        self.twists_refused = 0
        self.gate = CommandGate(config.cmd_vel)
        self.steady = Clock(clock_type=ClockType.STEADY_TIME)
        self.pub = self.create_publisher(TouchdownTarget, 'touchdown_targets', PLAN_QOS)
        self.create_subscription(FootContact, 'foot_contact', self.on_contact, EVENT_QOS)
        self.sub_cmd_vel = self.create_subscription(TwistStamped, 'cmd_vel', self.on_cmd_vel, 10)
        if config.cmd_vel.await_answer:
            self.get_logger().info('lockstep with a path follower: each touch-down waits for the /cmd_vel '
                                   f'answering the stance before it (at most {config.cmd_vel.timeout:g} s)')
            self.create_timer(min(0.1, config.cmd_vel.timeout), self.expire_holds, clock=self.steady)
        enable_live_tuning(self, LiveTuning(PARAMETERS, self.p, self.retune, lambda p: build(DEFAULTS, p)))
        for target in self.planner.initial():
            self.pub.publish(touchdown_target_msg(target, stamp_of(0.0)))
        g = self.planner.gait
        self.get_logger().info(
            f'speed {g.speed:.3f} m/s: beta_des^TD={g.beta_des_td:.4f} beta_des^LO={g.beta_des_lo:.4f} '
            f'omega={g.omega:.3f} rad/s, c3={self.planner.c3():.4f}')
        if config.heading.feedforward != 0.0 or config.heading.integral_gain != 0.0:
            self.get_logger().info(f"heading hold: feed-forward {config.heading.feedforward:+.5f} rad "
                                   f"(left +, right -), integral gain {config.heading.integral_gain:g}")

    def retune(self, names) -> None:
        """Tunables changed (``ros2 param set``; ``self.p`` holds them): to the planner, from the next
        touch-down."""
        p = self.p
        self.planner.retune(
            gains=LegAngleGains(p['gains.c1'], p['gains.c2']) if names & {'gains.c1', 'gains.c2'} else None,
            speed_loop_gain=p['speed_loop.ki'] if 'speed_loop.ki' in names else None,
            heading_gain=p['heading.gain'] if 'heading.gain' in names else None,
            heading_integral_gain=p['heading.integral_gain'] if 'heading.integral_gain' in names else None)

    def _climb(self, config: PlannerConfig):
        """The climb feedback the parameters name, or None (ParameterError naming them if there is none)."""
        if not config.climb_feedback:
            return None
        try:
            return load_feedback(config.climb_feedback, config.climb_incline, leg_geometry(self.p).crank_length)
        except (OSError, ValueError) as exc:
            raise ParameterError(f"parameters 'climb_feedback' = {config.climb_feedback!r}, 'climb_incline', and "
                                 f"the robot's crank (robot, climbing_design): {exc}") from None

    def _brake_plans(self, config: PlannerConfig):
        """The brake plans (None when the brake is off or there are none for the gait table)."""
        if not config.brake.enabled:
            return None
        if config.brake_plans:
            try:
                return BrakePlanTable.from_csv(config.brake_plans)
            except (OSError, ValueError) as exc:
                raise ParameterError(f"parameter 'brake_plans' = {config.brake_plans!r}: {exc}") from None
        if config.gait_table:
            self.get_logger().warning("no planned brake: the packaged brake plans are for the packaged gait "
                                      "table; give 'brake_plans' for this one (lls_analysis brake-table)")
            return None
        return BrakePlanTable.default()

    @staticmethod
    def _check_speed_in(table: GaitTable, speed: float) -> None:
        lo, hi = table.speed_range
        if not lo <= speed <= hi:
            raise ParameterError(f"parameter 'speed' = {speed:g} m/s is out of range: "
                                 f"allowed [{lo:.3f}, {hi:.3f}] (the gait table)")

    def on_cmd_vel(self, msg: TwistStamped) -> None:
        speed, yaw_rate = float(msg.twist.linear.x), float(msg.twist.angular.z)
        if math.isfinite(speed) and math.isfinite(yaw_rate):
            self._command_speed(speed)
            self._command_yaw_rate(yaw_rate)
        else:
            self.twists_refused += 1
            self.get_logger().warning(f'/cmd_vel (linear.x {speed}, angular.z {yaw_rate}) refused '
                                      f'({self.twists_refused} so far): keeping {self.planner.commanded:.3f} m/s, '
                                      f'{self.planner.yaw_rate.value:+.3f} rad/s')
        # a refused command is still the source's answer: the touch-downs held for it are planned
        self._plan(self.gate.on_command(ns_of(msg.header.stamp) * 1e-9))

    def _command_yaw_rate(self, yaw_rate: float) -> None:
        before = self.planner.yaw_rate.value
        outcome = self.planner.command_yaw_rate(yaw_rate)
        if outcome == CommandOutcome.CLAMPED and not self.clamping_yaw_rate:
            limit = self.planner.yaw_rate.limits.max_yaw_rate(self.planner.commanded)
            self.get_logger().warning(f'/cmd_vel angular.z = {yaw_rate:+.3f} rad/s is beyond the robot\'s range '
                                      f'+-{limit:.3f} rad/s at {self.planner.commanded:.3f} m/s: clamped')
        self.clamping_yaw_rate = outcome == CommandOutcome.CLAMPED
        if self.planner.yaw_rate.value != before:
            self.get_logger().info(f'commanded yaw rate {self.planner.yaw_rate.value:+.3f} rad/s '
                                   '(from the next touch-down)')

    def _command_speed(self, speed: float) -> None:
        before = self.planner.commanded
        outcome = self.planner.command_speed(speed)
        loop = self.planner.regulator.params
        if outcome == CommandOutcome.CLAMPED and not self.clamping:
            self.get_logger().warning(f'/cmd_vel linear.x = {speed:.3f} m/s is outside the speed range '
                                      f'[{loop.low:g}, {loop.high:g}] m/s: clamped to {self.planner.commanded:g}')
        self.clamping = outcome == CommandOutcome.CLAMPED
        if self.planner.commanded != before:
            self.get_logger().info(f'commanded speed {self.planner.commanded:.3f} m/s (from the next touch-down)')

    def on_contact(self, msg: FootContact) -> None:
        event = leg_event_of_contact(msg)
        self._plan(self.gate.offer(event, (event, msg.header.stamp), self.steady_now()))

    def _plan(self, events) -> None:
        """The gait events the gate lets go, (LegEvent, stamp) in order, to the planner; its targets out."""
        for event, stamp in events:
            target = self.planner.on_event(event)
            if target is not None:
                self.pub.publish(touchdown_target_msg(target, stamp))

    def steady_now(self) -> float:
        return self.steady.now().nanoseconds * 1e-9

    def expire_holds(self) -> None:
        awaited = self.gate.awaited
        answerable = self.sub_cmd_vel.get_publisher_count() > 0
        if awaited is not None and not answerable:
            self.get_logger().info(f'the stance closed at t={awaited:.3f} s waits for a /cmd_vel source to be '
                                   'matched here', throttle_duration_sec=1.0)
        events = self.gate.expire(self.steady_now(), answerable=answerable)
        if events:
            self.get_logger().warning(f'no /cmd_vel answered the stance closed at t={awaited:.3f} s within '
                                      f'{self.gate.params.timeout:g} s: planning with the last command '
                                      f'({self.gate.timeouts} so far)')
            self._plan(events)


def main(args=None) -> int:
    return run_node(LegAnglePlannerNode, 'leg_angle_planner', args)


if __name__ == '__main__':
    raise SystemExit(main())
