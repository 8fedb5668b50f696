"""``leg_angle_planner`` node: the stride-level leg-angle law (eqs. 2-4).

``ros2 run lls_control leg_angle_planner --ros-args -p speed:=1.0``

Subscribes to ``/gait_events`` (lls_msgs_py/GaitEvent) and ``/cmd_vel``
(geometry_msgs/Twist, linear.x = commanded forward speed [m/s], angular.z =
commanded yaw rate [rad/s], + counter-clockwise, REP-103). At every
event it feeds its pure core, :class:`lls_control.gait_planner.GaitPlanner`
(the leg-angle law of :mod:`lls_control.leg_angle_planner`); each
new target goes out on ``/touchdown_targets`` (lls_msgs_py/TouchdownTarget,
transient-local) with the crank motion of eq. (1) for that stance. The
commanded speed is latched at each touch-down: beta_des^TD, beta_des^LO,
omega and the crank phase come from the gait table at that speed, so one
stance is planned from one speed. A step of the command starts a
transition (``transition_*``, lls_control.speed_transition: the leg angles
of the gait at the robot's speed, or ahead of it when slowing into the slow
gaits, the crank ahead of it, then the command's gait), after a planned
brake of three stances for a step down (``brake_*``, lls_control.brake_plan);
small changes are
followed as a ramp of the gait's speed per stance (``ramp_*``, lls_control.speed_ramp:
moving the whole gait faster makes the robot stumble). At start one plan per
leg (step 0) is published from the gait at ``speed``.

Speed loop (lls_control.speed_regulator): the gait-table speed is the
command times a ratio learnt per stance from the planner's own leg odometry
(lls_control.leg_odometry, on the same events' hip and crank angles and the
board's gyro yaw). A command outside [speed_min, speed_max] is clamped, with
one warning per episode that names the range; a NaN or infinite one is
rejected, counted and logged, and the last speed kept.

Yaw rate (lls_control.yaw_rate_command): latched at each touch-down like the
speed, followed at most ``max_yaw_acceleration``; the heading hold's reference
moves at it and the legs get the turn's feed-forward steer (the rigid-body
model's turning gaits). It is clamped to the range the robot tracked at the
commanded speed (lls_control/data/turning_limits.csv), with one warning per
episode. A Twist with a NaN or infinite field is refused whole, counted and
logged: both commands keep their last value. Without a gyro the turn runs
open loop on the feed-forward.

Which beta^LO feeds which touch-down: see lls_control.leg_angle_planner
(parameter ``lo_source``).

Climbing (``climb_feedback``: ``packaged`` or a JSON file of ``lls_sim_run
identify-climb``): the planner runs the climb's stride feedback of
``climb_incline`` for the crank of ``crank_length`` (lls_control.climb_feedback):
its gait, both inputs of each stance from the odometry and the gyro, and the
stance hip's yaw hold in each plan; the speed command is then not used.

Tunable while it runs (``ros2 param set /leg_angle_planner c1 0.1``): c1, c2
(with ``gain_schedule`` false), ``speed_loop_gain``, ``heading_gain`` and
``heading_integral_gain``, each checked against its range (and c1 + c2 against
eq. (4)'s), from the next touch-down. The rest is read-only.
"""
from __future__ import annotations

import math

from geometry_msgs.msg import Twist
from rclpy.node import Node

from lls_control.brake_plan import BrakeParams, BrakePlanTable
from lls_control.climb_feedback import load_feedback
from lls_control.gait_planner import GaitPlanner
from lls_control.gait_table import GaitTable
from lls_control.heading_hold import HeadingHoldParams
from lls_control.leg_angle_law import LegAngleGains
from lls_control.leg_angle_planner import GainSchedule, LoSource, PlannerParams
from lls_control.speed_ramp import SpeedRamp
from lls_control.speed_regulator import CommandOutcome, SpeedLoopParams
from lls_control.speed_transition import TransitionParams
from lls_control.yaw_rate_command import YawRateCommand
from lls_control.nodes.conversions import leg_event_of, stamp_of, touchdown_target_msg
from lls_control.nodes.leg_geometry_params import GEOMETRY_PARAMETERS, leg_geometry
from lls_control.nodes.node_main import run_node
from lls_control.nodes.qos import EVENT_QOS, PLAN_QOS
from lls_control.nodes.parameters import (LiveTuning, ParameterError, ParamSpec, declare_parameters,
                                          enable_live_tuning)
from lls_msgs_py.msg import GaitEvent, TouchdownTarget

PARAMETERS = (
    ParamSpec('gain_schedule', True, '(c1, c2) scheduled by speed (c1_slow ... schedule_fast_speed); '
              'false: the fixed c1, c2'),
    ParamSpec('c1', LegAngleGains.c1, 'fixed gain c1 of eq. (2) on the last touch-down angle (the paper\'s), '
              'used when gain_schedule is false', -1.0, 1.0, read_only=False),
    ParamSpec('c2', LegAngleGains.c2, 'fixed gain c2 of eq. (2) on the last lift-off angle (the paper\'s)',
              -1.0, 1.0, read_only=False),
    ParamSpec('c1_slow', GainSchedule.slow.c1, 'scheduled c1 up to schedule_slow_speed', -1.0, 1.0),
    ParamSpec('c2_slow', GainSchedule.slow.c2, 'scheduled c2 up to schedule_slow_speed', -1.0, 1.0),
    ParamSpec('c1_fast', GainSchedule.fast.c1, 'scheduled c1 from schedule_fast_speed', -1.0, 1.0),
    ParamSpec('c2_fast', GainSchedule.fast.c2, 'scheduled c2 from schedule_fast_speed', -1.0, 1.0),
    ParamSpec('schedule_slow_speed', GainSchedule.slow_speed, 'robot speed up to which the slow gains '
              'hold [m/s]', 0.01, 10.0),
    ParamSpec('schedule_fast_speed', GainSchedule.fast_speed, 'robot speed from which the fast gains '
              'hold [m/s]', 0.01, 10.0),
    ParamSpec('speed', 1.0, 'commanded forward speed until /cmd_vel says otherwise [m/s], '
              'in [speed_min, speed_max]', 0.0, 10.0),
    ParamSpec('speed_min', SpeedLoopParams.low, 'slowest speed command: /cmd_vel below is clamped [m/s]',
              0.01, 10.0),
    ParamSpec('speed_max', SpeedLoopParams.high, 'fastest speed command: /cmd_vel above is clamped [m/s]',
              0.01, 10.0),
    ParamSpec('speed_loop_gain', SpeedLoopParams.ki, 'stride-level speed loop gain per stance on the '
              'odometry\'s speed; 0: open loop (the gait table alone)', 0.0, 1.0, read_only=False),
    ParamSpec('gait_table', '', 'gait table CSV (speed -> gait); empty: the packaged one'),
    ParamSpec('lo_source', PlannerParams.lo_source.value, 'which stance\'s beta^LO feeds the next touch-down',
              choices=tuple(s.value for s in LoSource)),
    ParamSpec('ramp_accel_slow', SpeedRamp.accel_slow, 'largest increase of the gait\'s speed per stance up to '
              'ramp_slow_speed [m/s]: a /cmd_vel step is followed as a ramp', 0.0001, 1.0),
    ParamSpec('ramp_accel_fast', SpeedRamp.accel_fast, 'largest increase of the gait\'s speed per stance from '
              'ramp_fast_speed [m/s]', 0.0001, 1.0),
    ParamSpec('ramp_slow_speed', SpeedRamp.slow_speed, 'robot speed up to which ramp_accel_slow holds [m/s]',
              0.01, 10.0),
    ParamSpec('ramp_fast_speed', SpeedRamp.fast_speed, 'robot speed from which ramp_accel_fast holds [m/s]',
              0.01, 10.0),
    ParamSpec('ramp_decel', SpeedRamp.decel, 'largest decrease of the gait\'s speed per stance [m/s]',
              0.0001, 1.0),
    ParamSpec('transition', TransitionParams.enabled, 'a /cmd_vel step starts a transition (leg angles at '
              'the robot\'s speed, the crank led towards the command); false: every step is a ramp'),
    ParamSpec('transition_enter', TransitionParams.enter, 'a new command at least this far from the '
              'odometry\'s stride speed starts a transition [m/s]', 0.001, 1.0),
    ParamSpec('transition_leave', TransitionParams.leave, 'the transition hands over to the command\'s gait '
              'when the stride speed is within this of it [m/s], <= transition_enter', 0.001, 1.0),
    ParamSpec('transition_lead_up', TransitionParams.lead_up, 'largest lead of the crank\'s speed over the '
              'robot\'s when speeding up [m/s]', 0.001, 1.0),
    ParamSpec('transition_lead_down_slow', TransitionParams.lead_down_slow, 'largest lead of the crank\'s '
              'speed below the robot\'s when slowing, up to transition_slow_speed [m/s]', 0.001, 1.0),
    ParamSpec('transition_lead_down_fast', TransitionParams.lead_down_fast, 'the same from '
              'transition_fast_speed (linear between) [m/s]', 0.001, 1.0),
    ParamSpec('transition_down_gain', TransitionParams.down_gain, 'fraction of the speed error the crank is '
              'led by when slowing [1]', 0.01, 1.0),
    ParamSpec('transition_slow_speed', TransitionParams.slow_speed, 'robot speed up to which '
              'transition_lead_down_slow holds [m/s]', 0.01, 10.0),
    ParamSpec('transition_fast_speed', TransitionParams.fast_speed, 'robot speed from which '
              'transition_lead_down_fast holds [m/s]', 0.01, 10.0),
    ParamSpec('transition_min_down_command', TransitionParams.min_down_command, 'a step down to a command '
              'below this is followed as a ramp [m/s]', 0.01, 10.0),
    ParamSpec('transition_legs_ahead_gain', TransitionParams.legs_ahead_gain, 'slowing to a command below '
              'transition_legs_ahead_below: the leg angles are those of the gait this fraction of the speed '
              'error above the robot\'s speed (keeps the lateral bounce) [1]', 0.0, 1.0),
    ParamSpec('transition_legs_ahead_max', TransitionParams.legs_ahead_max, 'the most the leg angles\' gait '
              'is ahead of the robot\'s speed [m/s]', 0.001, 1.0),
    ParamSpec('transition_legs_ahead_below', TransitionParams.legs_ahead_below, 'commands below which '
              'the leg angles run ahead when slowing [m/s]', 0.01, 10.0),
    ParamSpec('brake', BrakeParams.enabled, 'a step down of /cmd_vel starts with three stances planned through '
              'the rigid-body model (lls_control.brake_plan), then the transition'),
    ParamSpec('brake_fraction', BrakeParams.fraction, 'the planned brake aims at the speed this fraction of '
              'the step above the command [1]', 0.01, 0.99),
    ParamSpec('brake_min_step', BrakeParams.min_step, 'smaller steps down than this are left to the '
              'transition alone [m/s]', 0.001, 10.0),
    ParamSpec('brake_plans', '', 'brake plan CSV (lls_analysis brake-table), for the gait table in use; '
              'empty: the packaged one (for the packaged table)'),
    ParamSpec('heading_gain', HeadingHoldParams.gain, 'heading hold: touch-down angle offset per radian of '
              'heading error, from the gyro yaw in /gait_events (lls_control.heading_hold); 0: off [rad/rad]',
              0.0, 2.0, read_only=False),
    ParamSpec('heading_limit', HeadingHoldParams.limit, 'heading hold: largest touch-down angle offset [rad]',
              0.001, 0.2),
    ParamSpec('heading_integral_gain', HeadingHoldParams.integral_gain, 'heading hold: integral term, added '
              'per touch-down per radian of heading error (across a slope: lls_analysis steer) [rad/rad]',
              0.0, 1.0, read_only=False),
    ParamSpec('heading_integral_limit', HeadingHoldParams.integral_limit, 'heading hold: largest integral '
              'term [rad]', 0.001, 0.5),
    ParamSpec('heading_feedforward', HeadingHoldParams.feedforward, 'heading hold: steady steer, left + and '
              'right -, the traverse stride\'s (lls_analysis steer; 0 on level ground) [rad]', -0.5, 0.5),
    ParamSpec('yaw_rate', 0.0, 'commanded yaw rate until /cmd_vel says otherwise [rad/s], + counter-clockwise '
              '(clamped to the robot\'s range at the speed)', -5.0, 5.0),
    ParamSpec('max_yaw_acceleration', 0.5, 'the yaw rate followed moves towards the command by at most this '
              '[rad/s^2] (a step of the steer unloads the claws)', 0.01, 20.0),
    ParamSpec('climb_feedback', '', 'the climb\'s stride feedback: \'\' (none: eq. 2 and the speed loop), '
              '\'packaged\' or a JSON file of lls_sim_run identify-climb (docs/slopes.md)'),
    ParamSpec('climb_incline', 0.0, 'the incline whose climb feedback runs [rad], uphill', -math.pi / 2,
              math.pi / 2),
    ParamSpec('beta_min', PlannerParams.beta_min, 'smallest touch-down angle the hip can reach [rad]',
              0.01, 1.56),
    ParamSpec('beta_max', PlannerParams.beta_max, 'largest touch-down angle the hip can reach [rad]',
              0.01, 1.56),
) + GEOMETRY_PARAMETERS

#: eq. (4) keeps c3 = 1 - c1 - (beta_des^LO/beta_des^TD) c2 positive, so eq. (2)
#: stays a weighted average of the angles, only where |c1 + c2| < 1.
C1_PLUS_C2_RANGE = (-0.99, 0.99)


def check_gain_sums(p: dict) -> None:
    """ParameterError unless each (c1, c2) pair sums within C1_PLUS_C2_RANGE (at start and when tuned)."""
    lo, hi = C1_PLUS_C2_RANGE
    for c1, c2 in (('c1', 'c2'), ('c1_slow', 'c2_slow'), ('c1_fast', 'c2_fast')):
        if not lo <= p[c1] + p[c2] <= hi:
            raise ParameterError(
                f"parameters '{c1}' + '{c2}' = {p[c1] + p[c2]:g} is out of range: "
                f"allowed [{lo:g}, {hi:g}] (where c3 of eq. (4) is defined and positive)")


class LegAnglePlannerNode(Node):
    def __init__(self):
        super().__init__('leg_angle_planner')
        self.p = declare_parameters(self, PARAMETERS)
        check_gain_sums(self.p)
        if self.p['beta_min'] >= self.p['beta_max']:
            raise ParameterError(f"parameter 'beta_min' = {self.p['beta_min']:g} must be below "
                                 f"'beta_max' = {self.p['beta_max']:g}")
        table = GaitTable.from_csv(self.p['gait_table']) if self.p['gait_table'] else GaitTable.default()
        params = PlannerParams(LegAngleGains(self.p['c1'], self.p['c2']), self._schedule(), self.p['beta_min'],
                               self.p['beta_max'], self.p['lo_source'])
        loop = self._speed_loop(table)
        heading = HeadingHoldParams(self.p['heading_gain'], self.p['heading_limit'], self.p['heading_integral_gain'],
                                    self.p['heading_integral_limit'], self.p['heading_feedforward'])
        climb = self._climb()
        if climb is None:
            self.planner = GaitPlanner.at_speed(table, self.p['speed'], params, self._ramp(), loop,
                                                leg_geometry(self.p), heading, self._transition(), *self._brake())
            self.planner.yaw_rate = YawRateCommand(max_yaw_acceleration=self.p['max_yaw_acceleration'])
            self.planner.command_yaw_rate(self.p['yaw_rate'])
        else:
            self.planner = GaitPlanner(climb.gait(), params, None, self._ramp(), loop, leg_geometry(self.p),
                                       heading=heading, climb=climb)
            self.get_logger().info(f"climbing {math.degrees(climb.incline):g} deg: the climb's stride feedback "
                                   f"and the stance yaw hold (kp {climb.yaw_hold.kp:g}, kd {climb.yaw_hold.kd:g})")
        self.clamping = False
        self.clamping_yaw_rate = False
        self.twists_refused = 0
        self.pub = self.create_publisher(TouchdownTarget, 'touchdown_targets', PLAN_QOS)
        self.create_subscription(GaitEvent, 'gait_events', self.on_event, EVENT_QOS)
        self.create_subscription(Twist, 'cmd_vel', self.on_cmd_vel, 10)
        enable_live_tuning(self, LiveTuning(PARAMETERS, self.p, self.retune, check_gain_sums))
        for target in self.planner.initial():
            self.pub.publish(touchdown_target_msg(target, stamp_of(0.0)))
        g = self.planner.gait
        self.get_logger().info(
            f'speed {g.speed:.3f} m/s: beta_des^TD={g.beta_des_td:.4f} beta_des^LO={g.beta_des_lo:.4f} '
            f'omega={g.omega:.3f} rad/s, c3={self.planner.c3():.4f}')
        if self.p['heading_feedforward'] != 0.0 or self.p['heading_integral_gain'] != 0.0:
            self.get_logger().info(f"heading hold: feed-forward {self.p['heading_feedforward']:+.5f} rad "
                                   f"(left +, right -), integral gain {self.p['heading_integral_gain']:g}")

    def retune(self, names) -> None:
        """Tunables changed (``ros2 param set``; ``self.p`` holds them): to the planner, from the next
        touch-down."""
        p = self.p
        self.planner.retune(
            gains=LegAngleGains(p['c1'], p['c2']) if names & {'c1', 'c2'} else None,
            speed_loop_gain=p['speed_loop_gain'] if 'speed_loop_gain' in names else None,
            heading_gain=p['heading_gain'] if 'heading_gain' in names else None,
            heading_integral_gain=p['heading_integral_gain'] if 'heading_integral_gain' in names else None)

    def _schedule(self):
        if not self.p['gain_schedule']:
            return None
        try:
            return GainSchedule(LegAngleGains(self.p['c1_slow'], self.p['c2_slow']),
                                LegAngleGains(self.p['c1_fast'], self.p['c2_fast']),
                                self.p['schedule_slow_speed'], self.p['schedule_fast_speed'])
        except ValueError as exc:
            raise ParameterError(f'parameters schedule_slow_speed, schedule_fast_speed: {exc}') from None

    def _ramp(self) -> SpeedRamp:
        p = self.p
        try:
            return SpeedRamp(p['ramp_accel_slow'], p['ramp_accel_fast'], p['ramp_slow_speed'], p['ramp_fast_speed'],
                             p['ramp_decel'])
        except ValueError as exc:
            raise ParameterError(f'parameters ramp_slow_speed, ramp_fast_speed: {exc}') from None

    def _transition(self) -> TransitionParams:
        p = self.p
        try:
            return TransitionParams(
                enter=p['transition_enter'], leave=p['transition_leave'], lead_up=p['transition_lead_up'],
                lead_down_slow=p['transition_lead_down_slow'], lead_down_fast=p['transition_lead_down_fast'],
                slow_speed=p['transition_slow_speed'], fast_speed=p['transition_fast_speed'],
                min_down_command=p['transition_min_down_command'], down_gain=p['transition_down_gain'],
                legs_ahead_gain=p['transition_legs_ahead_gain'], legs_ahead_max=p['transition_legs_ahead_max'],
                legs_ahead_below=p['transition_legs_ahead_below'], enabled=p['transition'])
        except ValueError as exc:
            raise ParameterError(f'parameters transition_*: {exc}') from None

    def _climb(self):
        """The climb feedback the parameters name, or None (ParameterError naming them if there is none)."""
        source = self.p['climb_feedback']
        if not source:
            return None
        try:
            return load_feedback(source, self.p['climb_incline'], leg_geometry(self.p).crank_length)
        except (OSError, ValueError) as exc:
            raise ParameterError(f"parameters 'climb_feedback' = {source!r}, 'climb_incline', and the robot's "
                                 f"crank (robot, climbing_design): {exc}") from None

    def _brake(self) -> tuple:
        """(brake plans, brake parameters); no plans when the brake is off."""
        p = self.p
        params = BrakeParams(p['brake'], p['brake_fraction'], p['brake_min_step'])
        if not params.enabled:
            return None, params
        if p['brake_plans']:
            try:
                return BrakePlanTable.from_csv(p['brake_plans']), params
            except (OSError, ValueError) as exc:
                raise ParameterError(f"parameter 'brake_plans' = {p['brake_plans']!r}: {exc}") from None
        if p['gait_table']:
            self.get_logger().warning("no planned brake: the packaged brake plans are for the packaged gait "
                                      "table; give 'brake_plans' for this one (lls_analysis brake-table)")
            return None, params
        return BrakePlanTable.default(), params

    def _speed_loop(self, table: GaitTable) -> SpeedLoopParams:
        p = self.p
        if not p['speed_min'] < p['speed_max']:
            raise ParameterError(f"parameter 'speed_min' = {p['speed_min']:g} must be below "
                                 f"'speed_max' = {p['speed_max']:g} m/s")
        if not p['speed_min'] <= p['speed'] <= p['speed_max']:
            raise ParameterError(f"parameter 'speed' = {p['speed']:g} m/s is out of range: allowed "
                                 f"[{p['speed_min']:g}, {p['speed_max']:g}] (speed_min, speed_max)")
        lo, hi = table.speed_range
        if not lo <= p['speed'] <= hi:
            raise ParameterError(f"parameter 'speed' = {p['speed']:g} m/s is out of range: "
                                 f"allowed [{lo:.3f}, {hi:.3f}] (the gait table)")
        return SpeedLoopParams(p['speed_min'], p['speed_max'], p['speed_loop_gain'])

    def on_cmd_vel(self, msg: Twist) -> None:
        speed, yaw_rate = float(msg.linear.x), float(msg.angular.z)
        if not (math.isfinite(speed) and math.isfinite(yaw_rate)):
            self.twists_refused += 1
            self.get_logger().warning(f'/cmd_vel (linear.x {speed}, angular.z {yaw_rate}) refused '
                                      f'({self.twists_refused} so far): keeping {self.planner.commanded:.3f} m/s, '
                                      f'{self.planner.yaw_rate.value:+.3f} rad/s')
            return
        self._command_speed(speed)
        self._command_yaw_rate(yaw_rate)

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

    def on_event(self, msg: GaitEvent) -> None:
        target = self.planner.on_event(leg_event_of(msg))
        if target is not None:
            self.pub.publish(touchdown_target_msg(target, msg.header.stamp))


def main(args=None) -> int:
    return run_node(LegAnglePlannerNode, 'leg_angle_planner', args)


if __name__ == '__main__':
    raise SystemExit(main())
