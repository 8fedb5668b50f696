"""``supervisor`` node: arms the bridge, runs for a while, prints the summary.

``ros2 run lls_sim supervisor --ros-args -p duration:=20.0 -p cmd_speed:=1.0``

Used by scripts/run_stack.sh. It

1. calls the bridge's ``/bridge/arm`` (std_srvs/Trigger) until the bridge
   accepts (every controller has been heard), at most ``arm_timeout`` s; the
   reply says the robot time it armed at and its stepping (the summary's);
2. publishes the commanded speed and yaw rate (``cmd_speed``, ``cmd_yaw_rate``) on ``/cmd_vel`` (geometry_msgs/TwistStamped
   twist.linear.x, twist.angular.z, stamped now) every 50 ms of wall time, once the planner is matched; and ``speed_step`` = "T:V" publishes V at robot time T,
   ``yaw_rate_step`` = "T:R" the yaw rate R;
3. collects ``/foot_contact``, ``/ground_truth/track``, ``/odom`` and the bridge's
   ``/diagnostics``; after ``duration`` s of robot time it prints the
   summary (lls_sim.run_summary), writes it to ``summary_json`` (and the
   per-step metrics to ``steps_csv``) and exits 0.

It exits 1 when the bridge cannot be armed, when the bridge reports a safe
stop on /diagnostics, or when the gait is lost (no touch-down for
``stall_timeout`` s of robot time, and none came for ``stall_wall_timeout``
s of wall time: a lockstep graph at 25x real time runs a second of robot
time in 40 ms, less than an observer one DDS hop further down can lag on a
loaded machine).
"""
from __future__ import annotations

import json
import math
import time
from dataclasses import asdict
from types import SimpleNamespace

import numpy as np
import rclpy
from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import TwistStamped
from lifecycle_msgs.msg import State, Transition
from lifecycle_msgs.srv import ChangeState, GetState
from rclpy.qos import DurabilityPolicy, QoSProfile
from geometry_msgs.msg import PoseStamped
from nav_msgs.msg import Odometry
from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from std_msgs.msg import Bool
from std_srvs.srv import Trigger

from lls_control.contact_events import EventKind
from lls_control.nodes.conversions import armed_stepping, armed_time, leg_event_of_contact, ns_of, yaw_of
from lls_control.nodes.node_main import run_node
from lls_control.nodes.qos import EVENT_QOS, GROUND_TRUTH_QOS, ODOM_QOS
from lls_control.nodes.parameters import ParameterError, ParamSpec, declare_parameters
from lls_msgs_py.msg import FootContact, GroundTruthTrack
from lls_sim.mujoco_model.metrics import step_metrics, write_steps_csv
from lls_sim.recording.recording_log import LOG_FIELDS
from lls_sim.run_summary import bridge_caught_up, course_closure, cut_at_duration, odometry_caught_up, summarise

PARAMETERS = (
    ParamSpec('duration', 20.0, 'robot time to run after arming [s]', 0.01, 86400.0),
    ParamSpec('cmd_speed', 1.0, 'commanded forward speed published on /cmd_vel [m/s]', 0.0, 10.0),
    ParamSpec('speed_step', '', '"T:V": command V m/s at robot time T s (empty: none)'),
    ParamSpec('cmd_yaw_rate', 0.0, 'commanded yaw rate published on /cmd_vel [rad/s], + counter-clockwise',
              -5.0, 5.0),
    ParamSpec('yaw_rate_step', '', '"T:R": command the yaw rate R rad/s at robot time T s (empty: none)'),
    ParamSpec('publish_commands', True, 'publish /cmd_vel (false: another node does, e.g. the path follower)'),
    ParamSpec('course_length', 0.0, 'a course run (run_stack.sh --course): end when /path_follower/end comes and '
              'report the closure of a path this long [m] (0: no course)', 0.0, 1.0e4),
    ParamSpec('summary_json', '', 'write the summary here as JSON (empty: do not)'),
    ParamSpec('steps_csv', '', 'write the per-step metrics here as CSV (empty: do not)'),
    ParamSpec('arm_timeout', 60.0, 'give up arming the bridge after this [s, wall]', 0.1, 3600.0),
    ParamSpec('stall_timeout', 1.0, 'robot time without a touch-down that means the gait is lost [s]',
              0.05, 3600.0),
    ParamSpec('stall_wall_timeout', 1.0, 'and wall time without one arriving (lockstep runs many times '
              'faster than real time; in real time the two are the same) [s]', 0.05, 3600.0),
    ParamSpec('bridge', 'bridge', 'name of the bridge node'),
    ParamSpec('wait_for_recorder', False, 'arm only once a recorder takes /joint_states, /tf and the '
              'ground truth (run_stack.sh --record sets it: a short lockstep run can end before it subscribed)'),
    ParamSpec('start_grace', 5.0, 'extra robot time allowed for the first touch-down to reach us [s]',
              0.0, 600.0),
    ParamSpec('progress_period', 5.0, 'log a progress line every this much robot time [s]', 0.1, 3600.0),
    ParamSpec('drain_timeout', 2.0, 'at the end, wait at most this long for the leg odometry of the last '
              'stances still in flight and for the bridge\'s /diagnostics past the end before the summary '
              '[s, wall]', 0.0, 60.0),
)


#: The recorder's node name (run_stack.sh --record) and what a run's recording must hold from its start.
RECORDER_NODE = 'recorder'
RECORDED_TOPICS = ('joint_states', 'diagnostics', 'gait_events', 'foot_contact', 'tf', 'robot_description')
RECORDED_SIM_TOPICS = ('ground_truth/odom', 'ground_truth/leg_forces', '/clock')


def parse_speed_step(text: str, name: str = 'speed_step', low: float = 0.0, high: float = 10.0,
                     unit: str = 'm/s'):
    """'T:V' -> (T, V) or None; ParameterError naming the parameter ``name`` otherwise (V in [low, high])."""
    if not text:
        return None
    try:
        t, v = (float(x) for x in text.split(':'))
    except ValueError:
        raise ParameterError(f"parameter '{name}' = {text!r} is not 'T:V' (seconds:{unit})") from None
    if not (t >= 0 and low <= v <= high):
        raise ParameterError(f"parameter '{name}' = {text!r}: allowed T >= 0 s, V in [{low:g}, {high:g}] {unit}")
    return t, v


class Supervisor(Node):
    def __init__(self):
        super().__init__('supervisor')
        self.p = declare_parameters(self, PARAMETERS)
        self.step_change = parse_speed_step(self.p['speed_step'])
        self.yaw_step = parse_speed_step(self.p['yaw_rate_step'], 'yaw_rate_step', -5.0, 5.0, 'rad/s')
        #: Robot time [s] the speed (yaw-rate) step was published (None: no step yet).
        self.command_changed = None
        self.yaw_rate_changed = None
        self.yaw_rate = self.p['cmd_yaw_rate']
        self.exit_code = 0
        self.commanded = self.p['cmd_speed']
        #: The bridge's stepping, from its arm reply (None: not armed, or it did not say).
        self.stepping = None
        self.events = []
        self.log = {k: [] for k in LOG_FIELDS}
        self.diag = {}
        self.armed_wall = None
        self.armed_robot = None
        self.robot_time = None
        self.last_td = self.last_td_wall = None
        self.robot_clock = None           # hardware: (backend time, monotonic arrival, real-time factor)
        self.arm_call = None
        self.next_progress = None
        self.ending = None                # the run's end reached: (wall, robot time after arming, monotonic)
        self.started = time.monotonic()
        steady = Clock(clock_type=ClockType.STEADY_TIME)
        self.arm_client = self.create_client(Trigger, f"{self.p['bridge']}/arm")
        self.get_state_client = self.create_client(GetState, f"{self.p['bridge']}/get_state")
        self.change_state_client = self.create_client(ChangeState, f"{self.p['bridge']}/change_state")
        self.lifecycle_call = None
        self.pub_cmd = self.create_publisher(TwistStamped, 'cmd_vel', 10) if self.p['publish_commands'] else None
        # The board's contact changes as the bridge sends them (as the planner takes them): arming waits
        # until this subscription is matched, so no touch-down of the run is missed here.
        self.sub_events = self.create_subscription(FootContact, 'foot_contact', self.on_contact, EVENT_QOS)
        self.sub_odom = self.create_subscription(GroundTruthTrack, 'ground_truth/track', self.on_track,
                                                 GROUND_TRUTH_QOS)
        self.leg_odometry = []      # (t, x, y) of /odom, the robot's own estimate, one per stance
        self.sub_leg_odometry = self.create_subscription(Odometry, 'odom', self.on_leg_odometry, ODOM_QOS)
        self.create_subscription(DiagnosticArray, 'diagnostics', self.on_diagnostics, 10)
        self.course_done = None
        self.follower_ready = False
        if self.p['course_length'] > 0.0:
            latched = QoSProfile(depth=1, durability=DurabilityPolicy.TRANSIENT_LOCAL)
            self.create_subscription(PoseStamped, 'path_follower/end', self.on_course_done, latched)
            self.create_subscription(Bool, 'path_follower/ready', self.on_follower_ready, latched)
        self.create_timer(0.05, self.tick, clock=steady)

    # ------------------------------------------------------------ inputs
    def on_contact(self, msg: FootContact) -> None:
        event = leg_event_of_contact(msg)
        self.events.append(event)
        if event.kind == EventKind.TOUCHDOWN:
            self.last_td, self.last_td_wall = event.time, time.monotonic()

    def on_track(self, msg: GroundTruthTrack) -> None:
        """The ground truth's samples since the last message (the bridge's batch of /ground_truth/odom)."""
        for key in LOG_FIELDS:
            self.log[key].extend(getattr(msg, key))
        if len(msg.t):
            self.robot_time = float(msg.t[-1])
            if self.armed_wall is not None and self.ending is None:
                self.apply_steps(self.robot_time)     # at once: the tick may come seconds of robot time later

    def on_leg_odometry(self, msg: Odometry) -> None:
        p = msg.pose.pose.position
        self.leg_odometry.append((ns_of(msg.header.stamp) * 1e-9, p.x, p.y, yaw_of(msg.pose.pose.orientation)))

    def on_course_done(self, msg: PoseStamped) -> None:
        """The path follower's end: the /odom pose (t, x, y, yaw) it ended at."""
        p = msg.pose.position
        self.course_done = (ns_of(msg.header.stamp) * 1e-9, p.x, p.y, yaw_of(msg.pose.orientation))
        self.get_logger().info(f'path follower: the end of the course at t={self.course_done[0]:.3f} s')

    def on_diagnostics(self, msg: DiagnosticArray) -> None:
        for st in msg.status:
            if st.name == 'lls_sim: bridge':
                self.diag = {kv.key: kv.value for kv in st.values}
                if 'time' in self.diag:
                    rtf = float(self.diag.get('real_time_factor', 0.0))
                    self.robot_clock = (float(self.diag['time']), time.monotonic(), rtf if rtf > 0.0 else 1.0)

    # ------------------------------------------------------------ run
    def now_robot(self):
        """Robot time [s]: sim time from ground truth, else the bridge's clock (the board's).

        Without ground truth the bridge's /diagnostics carry its backend time (the board's clock:
        the gait events' stamps are on it) and the real-time factor since arming; between two
        of them the clock is extrapolated with that factor. An emulator slowed down with
        --time-scale runs slower than the wall clock, and so do the duration and the stall check.
        """
        if self.robot_time is not None:
            return self.robot_time
        if self.robot_clock is not None:
            t, at, rtf = self.robot_clock
            return t + rtf * (time.monotonic() - at)
        if self.armed_wall is not None:
            return time.monotonic() - self.armed_wall
        return None

    def tick(self) -> None:
        if self.armed_wall is None:
            self.try_arm()
            return
        if self.ending is not None:
            self.end_run()
            return
        if self.diag.get('state') == 'safe_stop':
            self.get_logger().error('the bridge is in safe stop (a controller went silent or the '
                                    'link was lost; see its log): ending the run')
            self.finish(1)
            return
        t = self.now_robot()
        if t is None:
            return
        elapsed = t - self.armed_robot
        self.apply_steps(t)
        # The commands as a stream, the way a teleop sends them: one lost to a late match is
        # made good at the next tick.
        self.publish_speed()
        self.report_progress(elapsed)
        # Before the first touch-down reaches us, the graph may still be matching its last DDS
        # endpoints (the robot runs on its servo's plans meanwhile): a longer grace then.
        last = self.last_td if self.last_td is not None else self.armed_robot + self.p['start_grace']
        last_wall = self.last_td_wall if self.last_td_wall is not None else self.armed_wall
        stalled_wall = time.monotonic() - last_wall > self.p['stall_wall_timeout']
        if elapsed > self.p['stall_timeout'] and t - last > self.p['stall_timeout'] and stalled_wall:
            self.get_logger().error(f'gait lost: no touch-down for {t - last:.2f} s of robot time')
            self.finish(1)
        elif elapsed >= self.p['duration'] or self.course_done is not None:
            self.end_run()

    def apply_steps(self, t: float) -> None:
        """The speed and yaw-rate steps due by robot time ``t`` [s]: in force, and on /cmd_vel at once."""
        elapsed, changed = t - self.armed_robot, False
        if self.step_change and elapsed >= self.step_change[0]:
            self.commanded = self.step_change[1]
            self.command_changed = t
            self.get_logger().info(f'speed step: {self.commanded:.3f} m/s at t={elapsed:.2f} s')
            self.step_change, changed = None, True
        if self.yaw_step and elapsed >= self.yaw_step[0]:
            self.yaw_rate = self.yaw_step[1]
            self.yaw_rate_changed = t
            self.get_logger().info(f'yaw-rate step: {self.yaw_rate:+.3f} rad/s at t={elapsed:.2f} s')
            self.yaw_step, changed = None, True
        if changed:
            self.publish_speed()

    def report_progress(self, elapsed: float) -> None:
        """A line for each ``progress_period`` mark of robot time passed, up to ``duration``: a lockstep
        graph at 50x real time passes 2.5 s of robot time between two 50 ms ticks."""
        period = self.p['progress_period']
        while self.next_progress is not None and self.next_progress <= min(elapsed, self.p['duration']) + 1e-9:
            self.get_logger().info(self.progress_line(self.next_progress, elapsed))
            self.next_progress += period

    def progress_line(self, mark: float, elapsed: float) -> str:
        """'progress: t=10.0 of 20 s robot time, 28 strides, 0.93 m/s, 1.6x real time' (log-friendly): the
        strides and the speed over the last period up to robot time ``mark`` after arming, the real-time
        factor up to ``elapsed``."""
        end = self.armed_robot + mark
        strides = sum(1 for e in self.events if e.kind == EventKind.TOUCHDOWN and e.time <= end + 1e-9) // 2
        wall = time.monotonic() - self.armed_wall
        speed = ''
        t = np.asarray(self.log['t'])
        if len(t) >= 2 and t[0] < end:
            t0 = max(t[0], end - self.p['progress_period'])
            x0, x1 = np.interp((t0, end), t, self.log['x'])
            y0, y1 = np.interp((t0, end), t, self.log['y'])
            if end > t0:
                speed = f', {math.hypot(x1 - x0, y1 - y0) / (end - t0):.3f} m/s'
        return (f"progress: t={mark:.1f} of {self.p['duration']:g} s robot time, {strides} strides{speed}, "
                f'{elapsed / wall if wall > 0 else 0.0:.2f}x real time')

    def try_arm(self) -> None:
        if time.monotonic() - self.started > self.p['arm_timeout']:
            why = self.diag.get('state', 'no answer from the bridge')
            self.get_logger().error(f"could not arm /{self.p['bridge']} within {self.p['arm_timeout']:g} s ({why})")
            self.exit_code = 1
            rclpy.try_shutdown()
            return
        if self.arm_call is not None or not self.arm_client.service_is_ready():
            return
        if not self.diag:                  # a bridge that waits to be configured publishes nothing yet
            self.configure_bridge()
            return
        if not self.graph_connected():
            return
        self.arm_call = self.arm_client.call_async(Trigger.Request())
        self.arm_call.add_done_callback(self.on_arm_reply)

    def configure_bridge(self) -> None:
        """Drive the bridge's lifecycle to inactive (configured) if it waits unconfigured (its
        configure_on_start false): get_state, then change_state configure, once."""
        if self.lifecycle_call is not None or not self.get_state_client.service_is_ready():
            return
        self.lifecycle_call = self.get_state_client.call_async(GetState.Request())

        def on_state(future):
            reply = future.result()
            if reply is not None and reply.current_state.id == State.PRIMARY_STATE_UNCONFIGURED:
                self.get_logger().info(f"configuring /{self.p['bridge']} (ros2 lifecycle: configure)")
                self.lifecycle_call = self.change_state_client.call_async(
                    ChangeState.Request(transition=Transition(id=Transition.TRANSITION_CONFIGURE)))
            else:
                self.lifecycle_call = None
        self.lifecycle_call.add_done_callback(on_state)

    def on_follower_ready(self, msg) -> None:
        self.follower_ready = bool(msg.data)

    def graph_connected(self) -> bool:
        """Arm only once what the run is measured from reaches us (else early events are lost)."""
        if not self.diag:
            return False          # the bridge's first /diagnostics says which backend it runs
        if self.sub_events.get_publisher_count() < 1:
            return False
        if self.diag.get('backend') == 'mujoco' and self.sub_odom.get_publisher_count() < 1:
            return False
        if self.sub_leg_odometry.get_publisher_count() < 1:
            return False          # leg_odometry's /odom (its history reaches us even if matched late)
        # The event -> plan chain is matched end to end (else the first stances run on old plans):
        # the planner (and we) on /foot_contact, both controllers on /touchdown_targets.
        chain = (self.count_subscribers('foot_contact') >= 2 and self.count_subscribers('touchdown_targets') >= 2)
        if chain and self.p['publish_commands']:
            # our /cmd_vel reaches the planner (else a command step could be lost to discovery)
            chain = self.pub_cmd.get_subscription_count() >= 1
        if chain and self.p['course_length'] > 0.0:
            # a course: the follower says both its ends are matched, and we take /odom too
            chain = self.follower_ready and self.count_subscribers('odom') >= 2
        if chain and self.p['wait_for_recorder']:
            sim = self.diag.get('backend') == 'mujoco'
            topics = RECORDED_TOPICS + (RECORDED_SIM_TOPICS if sim else ())
            return all(self.recorder_takes(topic) for topic in topics)
        return chain

    def recorder_takes(self, topic: str) -> bool:
        """Whether the recorder node subscribes to ``topic`` (by its name: a count of subscribers cannot
        tell the recorder from the graph's own nodes, and a short lockstep run ends in well under the
        recorder's discovery period)."""
        return any(info.node_name == RECORDER_NODE for info in self.get_subscriptions_info_by_topic(topic))

    def on_arm_reply(self, future) -> None:
        self.arm_call = None
        reply = future.result()
        if reply is None or not reply.success:
            self.get_logger().info(f"waiting to arm: {reply.message if reply else 'no reply'}",
                                   throttle_duration_sec=2.0)
            return
        self.armed_wall = time.monotonic()
        # The robot time the bridge armed at, from its reply: the run's steps are counted from it
        # (what the ground truth says by the time the reply is read depends on the load).
        at = armed_time(reply.message)
        self.stepping = armed_stepping(reply.message)
        self.armed_robot = at if at is not None else (self.now_robot() or 0.0)
        self.next_progress = self.p['progress_period']
        self.publish_speed()
        self.get_logger().info(f"bridge armed; running {self.p['duration']:g} s at {self.commanded:.3f} m/s")

    def publish_speed(self) -> None:
        """The commands in force on /cmd_vel: the speed and the yaw rate."""
        if not self.p['publish_commands']:
            return
        msg = TwistStamped()
        msg.header.stamp, msg.header.frame_id = self.get_clock().now().to_msg(), 'base_link'
        msg.twist.linear.x = float(self.commanded)
        msg.twist.angular.z = float(self.yaw_rate)
        self.pub_cmd.publish(msg)

    def end_run(self) -> None:
        """The run has reached its end: its robot and wall time are taken now, and the summary waits, at
        most ``drain_timeout`` of wall time, for the leg odometry's poses of the stances that ended
        before it (they come two hops after the events; a lockstep run of 10 s is over in 0.5 s), and
        for the bridge's /diagnostics sent at or after it (the periods and late plans it counted)."""
        now = time.monotonic()
        if self.ending is None:
            self.ending = (now - self.armed_wall, (self.now_robot() or 0.0) - self.armed_robot, now)
        end = self.armed_robot + min(self.ending[1], self.run_length())
        lagging = [what for what, done in (
            ("the leg odometry (its last stances are not in the summary)",
             odometry_caught_up(self.events, self.leg_odometry, end)),
            ("the bridge's /diagnostics (its counters end before the run)", bridge_caught_up(self.diag, end)))
            if not done]
        if not lagging:
            self.finish(0)
        elif now - self.ending[2] >= self.p['drain_timeout']:
            self.get_logger().warning(f"not caught up with the run's end within {self.p['drain_timeout']:g} s: "
                                      + '; '.join(lagging))
            self.finish(0)

    def run_length(self) -> float:
        """Robot time [s] after arming that the run's figures cover: ``duration``, or to a course's end."""
        return self.p['duration'] if self.course_done is None else self.course_done[0] - self.armed_robot

    def finish(self, code: int) -> None:
        """Summary, steps.csv and summary.json of the run, cut at ``duration`` of robot time, or a
        course's at the pose the follower ended at.

        The check runs every 50 ms of wall time, a varying amount of robot time past the
        end; what came after it is left out, so two lockstep runs report the same steps, and
        the wall time is that of the run to its end at the run's real-time factor (cut_at_duration).
        """
        if self.ending is not None:
            wall, robot = self.ending[:2]
        else:
            wall, robot = time.monotonic() - self.armed_wall, (self.now_robot() or 0.0) - self.armed_robot
        if code == 0:
            robot, wall = cut_at_duration(robot, wall, self.run_length())
        end = self.armed_robot + robot
        keep = np.asarray(self.log['t']) <= end + 1e-9
        log = {k: np.asarray(v)[keep] for k, v in self.log.items()}
        events = [e for e in self.events if e.time <= end + 1e-9]
        summary = summarise(events, log, self.commanded, wall, robot,
                            periods=int(self.diag.get('periods', 0)),
                            periods_late=int(self.diag.get('periods_late', 0)),
                            plans_late=int(self.diag.get('stance_plans_late', 0))
                            + int(self.diag.get('swing_plans_late', 0)),
                            plans_rejected=int(self.diag.get('plans_rejected', 0)),
                            odometry=[o for o in self.leg_odometry if o[0] <= end + 1e-9],
                            command_changed=self.command_changed, start_time=self.armed_robot,
                            commanded_yaw_rate=self.yaw_rate, yaw_rate_changed=self.yaw_rate_changed,
                            along_path=self.p['course_length'] > 0.0)
        text = summary.text()
        closure = None
        if self.p['course_length'] > 0.0 and len(self.leg_odometry) >= 2 and len(log['t']) >= 2:
            end = self.course_done or self.leg_odometry[-1]
            # ground truth from the whole log: the end's pose is interpolated between the samples around it
            closure = course_closure({k: np.asarray(v) for k, v in self.log.items()}, self.leg_odometry,
                                     self.p['course_length'], end)
            text += '\n' + closure.text() + ('' if self.course_done else ' (the follower had not finished)')
        print(text, flush=True)
        if self.p['steps_csv']:
            write_steps_csv(self.p['steps_csv'], step_metrics(SimpleNamespace(log=log, events=events)))
        if self.p['summary_json']:
            with open(self.p['summary_json'], 'w') as fh:
                json.dump({**summary.as_dict(), 'stepping': self.stepping,
                           'course': None if closure is None else {**asdict(closure),
                                                                   'done': self.course_done is not None},
                           'exit_code': code, 'bridge': self.diag}, fh, indent=2)
        self.exit_code = code
        rclpy.try_shutdown()


def main(args=None) -> int:
    return run_node(Supervisor, 'supervisor', args)


if __name__ == '__main__':
    raise SystemExit(main())
