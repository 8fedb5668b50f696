"""``bridge`` node: the robot (MuJoCo or the real board) on the ROS graph.

``ros2 run lls_sim bridge --ros-args -p backend:=mujoco``

Publishes, every control tick (1 kHz), all stamped with the backend's time:

- ``/joint_states`` (sensor_msgs/JointState): left_hip, left_crank,
  right_hip, right_crank; position [rad] and velocity [rad/s] from the motor
  encoders, effort [N m] the applied joint torque;
- ``/foot_contact`` (lls_msgs_py/FootContact): the raw contact switches;
- ``/clock`` (rosgraph_msgs/Clock), simulation only, every ``clock_decimation``
  ticks (default 10: 100 Hz; the controllers work from the samples' stamps);
- ``/ground_truth/odom`` (nav_msgs/Odometry, odom -> base_link, REP-103) and
  ``/ground_truth/leg_forces`` (lls_msgs_py/LegForces): simulation only, every
  ``ground_truth_decimation`` ticks, for analysis (controllers must not use them);
- ``/diagnostics`` (diagnostic_msgs/DiagnosticArray), once a second.

Subscribes to ``/<source>/joint_commands`` (lls_msgs_py/ImpedanceCommand) for
each name in ``command_sources`` and executes them at the physics rate
(tau = kp (q_des - q) + kd (qd_des - qd) + tau_ff).

Safety: the motors are not driven until the bridge is armed (service
``~/arm``, std_srvs/Trigger, accepted once every command source has been
heard; ``~/disarm`` to stop). In real time, a source silent for longer than
``command_timeout`` (default 50 ms of the backend's clock: sim time, or the
board's, which an emulator slowed down with ``--time-scale`` or paused by a
stall of its own runs slower than the wall clock) disarms the motors (zero
torque) until re-armed. In lockstep, time does not pass without the commands, so the late
source's joints get zero torque while the bridge waits, and after
``lockstep_timeout`` the bridge logs which node is late. On shutdown every
motor gets zero torque first.

Stepping (``stepping``): ``lockstep`` advances one control period when every
source has answered the current tick (deterministic); ``realtime`` paces the
physics to the wall clock and applies commands as they arrive.
"""
from __future__ import annotations

import collections
import math
import threading
import time

from builtin_interfaces.msg import Time
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from nav_msgs.msg import Odometry
from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from rosgraph_msgs.msg import Clock as ClockMsg
from sensor_msgs.msg import JointState
from std_srvs.srv import Trigger

from lls_control.conventions import yaw_paper_to_ros
from lls_control.impedance import JointImpedance
from lls_control.nodes.conversions import ns_of, stamp_of
from lls_control.nodes.node_main import run_node
from lls_control.nodes.qos import GROUND_TRUTH_QOS, TICK_QOS
from lls_control.nodes.parameters import ParameterError, ParamSpec, declare_parameters
from lls_msgs_py.msg import FootContact, ImpedanceCommand, LegForces
from lls_sim.bridge.backend import BackendError
from lls_sim.bridge.command_supervision import CommandSupervisor, LatencyStats

PARAMETERS = (
    ParamSpec('backend', 'mujoco', 'what drives the robot', choices=('mujoco', 'serial')),
    ParamSpec('stepping', 'lockstep', 'lockstep (deterministic) or realtime (paced to the wall clock)',
              choices=('lockstep', 'realtime')),
    ParamSpec('control_rate', 1000.0, 'control ticks per second [Hz]', 50.0, 5000.0),
    ParamSpec('command_timeout', 0.05,
              'silence after which a source\'s joints get zero torque [s of the robot\'s clock]', 0.001, 10.0),
    ParamSpec('lockstep_timeout', 2.0, 'lockstep wait after which the late node is reported [s]',
              0.01, 600.0),
    ParamSpec('command_sources', ['crank_controller', 'swing_controller'],
              'controller nodes whose /<name>/joint_commands the bridge executes'),
    ParamSpec('speed', 1.0, 'MuJoCo: start on the gait table\'s gait at this speed [m/s]', 0.05, 10.0),
    ParamSpec('seed', 0, 'MuJoCo: random seed of the simulation', 0, 2**31 - 1),
    ParamSpec('port', '', 'serial: the board\'s serial device (e.g. /dev/ttyUSB0)'),
    ParamSpec('baudrate', 3000000, 'serial: baud rate of the board link', 9600, 12000000),
    ParamSpec('link_timeout', 0.05, 'serial: silence after which the link is down, a safe stop '
              '[s, counted in board periods]', 0.005, 10.0),
    ParamSpec('ground_truth_decimation', 5, 'publish ground truth every N ticks (sim only)', 1, 1000),
    ParamSpec('clock_decimation', 10, 'publish /clock every N ticks (sim only; every node with '
              'use_sim_time receives it)', 1, 1000),
    ParamSpec('diagnostics_period', 1.0, 'seconds between /diagnostics messages', 0.05, 60.0),
    ParamSpec('arm_on_start', False, 'arm as soon as every command source has been heard'),
    ParamSpec('resend_period', 0.02, 'lockstep: re-publish an unanswered tick after this [s]', 0.005, 10.0),
)


def make_backend(p: dict, logger):
    """The backend named by the parameters (raises BackendError)."""
    if p['backend'] == 'mujoco':
        from lls_sim.bridge.mujoco_backend import MujocoBackend
        try:
            return MujocoBackend(speed=p['speed'], seed=p['seed'],
                                 control_period=1.0 / p['control_rate'])
        except ValueError as err:  # speed outside the gait table, or a rate the model cannot step
            name = 'control_rate' if 'control period' in str(err) else 'speed'
            raise ParameterError(f"parameter '{name}' = {p[name]!r}: {err}") from err
    try:
        from lls_sim.bridge.serial_backend import SerialBackend
    except ImportError as err:
        raise BackendError(f'the serial backend is not available: {err}') from err
    if not p['port']:
        raise ParameterError("parameter 'port' is empty: the serial backend needs the board's device")
    from lls_sim.board.link import LinkParams
    from lls_sim.bridge.serial_backend import SerialParams
    params = SerialParams(link=LinkParams(silence_timeout=p['link_timeout']))
    return SerialBackend(p['port'], baudrate=p['baudrate'], logger=logger, params=params)


class Bridge(Node):
    """Runs the backend, publishes its sensors, executes the controllers' commands."""

    def __init__(self):
        super().__init__('bridge')
        self.p = declare_parameters(self, PARAMETERS)
        if self.p['backend'] == 'serial' and self.p['stepping'] == 'lockstep':
            raise ParameterError("parameter 'stepping' = 'lockstep' needs a simulated backend: "
                                 "the serial board runs in real time (allowed: 'realtime')")
        self.backend = make_backend(self.p, self.get_logger())
        self.dt = 1.0 / self.p['control_rate']
        self.lockstep = self.p['stepping'] == 'lockstep'
        self.lock = threading.RLock()
        self.steady = Clock(clock_type=ClockType.STEADY_TIME)
        self.supervisor = CommandSupervisor(self.p['command_sources'], self.p['command_timeout'])
        self.latency = LatencyStats()
        self.state = 'disarmed'           # disarmed | armed | safe_stop
        self.armed_at = 0.0
        self.tick = 0
        self.tick_ns = 0
        self.tick_sent_at = 0.0           # wall (monotonic) time the current tick was first published
        self.published_at = 0.0           # ... last published (first time or re-sent)
        self.sent_at = collections.OrderedDict()   # stamp [ns] -> first publication, recent ticks
        self.tick_zeroed = False          # lockstep: late joints already zeroed this tick
        self.last_late_report = 0.0
        self.ticks_late = 0
        self.ticks_stepped = 0
        self.wall_start = None
        self.sim_start = self.backend.time
        self.stale_commands = 0
        self._make_interfaces()
        self.publish_tick()
        if self.lockstep:
            self.create_timer(0.005, self.lockstep_watch, clock=self.steady)
        elif self.backend.simulated:
            # Paced by a steady-clock timer in the executor's own thread: a second Python
            # thread would contend with the command callbacks for the GIL (in one process
            # with the controllers, `graph`, that made most ticks late).
            self.create_timer(self.dt, self.realtime_tick, clock=self.steady)
        elif not self.backend.drive_periods(self.realtime_tick):
            # Hardware: the board's reader thread runs the tick as each STATE arrives (a thread
            # of ours woken per period would cost a hand-over of the GIL every period).
            raise BackendError(f"the {self.p['backend']} backend cannot drive real-time periods "
                               '(Backend.drive_periods)')
        self.create_timer(self.p['diagnostics_period'], self.publish_diagnostics, clock=self.steady)
        self.get_logger().info(
            f"backend={self.p['backend']} stepping={self.p['stepping']} "
            f"rate={self.p['control_rate']:g} Hz, sources={self.p['command_sources']}: disarmed "
            f"(call ~/arm)")

    # ------------------------------------------------------------------ wiring
    def _make_interfaces(self) -> None:
        self.pub_js = self.create_publisher(JointState, '/joint_states', TICK_QOS)
        self.pub_fc = self.create_publisher(FootContact, '/foot_contact', TICK_QOS)
        self.pub_diag = self.create_publisher(DiagnosticArray, '/diagnostics', 10)
        self.pub_clock = None
        self.pub_odom = self.pub_forces = None
        if self.backend.simulated:
            self.pub_clock = self.create_publisher(ClockMsg, '/clock', TICK_QOS)
            self.pub_odom = self.create_publisher(Odometry, '/ground_truth/odom', GROUND_TRUTH_QOS)
            self.pub_forces = self.create_publisher(LegForces, '/ground_truth/leg_forces', GROUND_TRUTH_QOS)
        for source in self.p['command_sources']:
            self.create_subscription(
                ImpedanceCommand, f'/{source}/joint_commands',
                lambda msg, s=source: self.on_command(s, msg), TICK_QOS)
        self.create_service(Trigger, '~/arm', self.on_arm)
        self.create_service(Trigger, '~/disarm', self.on_disarm)

    # ------------------------------------------------------------------ arming
    def on_arm(self, _req, resp):
        with self.lock:
            if not self.supervisor.ever_heard_all():
                missing = [s.name for s in self.supervisor.sources.values() if s.last_arrival is None]
                resp.success, resp.message = False, f'not ready: no command yet from {", ".join(missing)}'
                return resp
        self.arm()
        resp.success, resp.message = True, 'armed'
        return resp

    def arm(self) -> None:
        """Drive the motors from now on (every source has been heard; lock NOT held).

        The backend's arm() may wait for the board to confirm (serial: up to
        arm_timeout for a STATE that says ARMED); the board's reader thread,
        which delivers that STATE, runs the tick under the lock.
        """
        self.backend.arm()
        with self.lock:
            self.state = 'armed'
            self.armed_at = self.backend.time     # command supervision runs on the robot's clock
            for st in self.supervisor.sources.values():
                st.silent = False
                st.last_stamp_ns = None   # answers given while disarmed were not applied
            self.wall_start = time.monotonic()
            self.sim_start = self.backend.time
            self.get_logger().info('armed: motors driven by the controllers')
            self.publish_tick()   # ask for this tick's commands again; its wait starts now

    def on_disarm(self, _req, resp):
        with self.lock:
            self.disarm('disarm requested')
        resp.success, resp.message = True, 'disarmed: zero torque'
        return resp

    def disarm(self, reason: str, safe_stop: bool = False) -> None:
        self.backend.disarm()
        if self.state != 'disarmed' or safe_stop:
            log = self.get_logger().error if safe_stop else self.get_logger().info
            log(f'motors at zero torque ({reason})')
        self.state = 'safe_stop' if safe_stop else 'disarmed'

    # ------------------------------------------------------------------ commands
    def on_command(self, source: str, msg: ImpedanceCommand) -> None:
        if self._take_command(source, msg):
            self.arm()      # arm_on_start: outside the lock (see arm())

    def _take_command(self, source: str, msg: ImpedanceCommand) -> bool:
        """Supervise and apply one command; True if the bridge should arm now (arm_on_start)."""
        stamp_ns = ns_of(msg.header.stamp)
        now = time.monotonic()
        with self.lock:
            if self.lockstep and stamp_ns != self.tick_ns:
                self.stale_commands += 1
                return False
            try:
                cmds = [JointImpedance(n, p, v, e, kp, kd) for n, p, v, e, kp, kd in zip(
                    msg.name, msg.position, msg.velocity, msg.effort, msg.kp, msg.kd)]
            except ValueError as err:
                self.get_logger().error(f'rejected command from {source}: {err}',
                                        throttle_duration_sec=1.0)
                return False
            if (self.supervisor.record(source, stamp_ns, msg.name, self.backend.time)
                    and self.state == 'armed'):
                self.get_logger().info(f'commands from {source} resumed')
            sent = self.sent_at.get(stamp_ns)
            if sent is not None:       # also a late answer to an earlier tick (real time)
                self.latency.add(now - sent)
            if self.state == 'armed':
                self.backend.apply(cmds, stamp_ns * 1e-9)
            if self.lockstep and self.state == 'armed' and self.supervisor.answered_all(self.tick_ns):
                self.step_and_publish()
                return False
            return (self.p['arm_on_start'] and self.state == 'disarmed' and self.ticks_stepped == 0
                    and self.supervisor.ever_heard_all())

    # ------------------------------------------------------------------ stepping
    def step_and_publish(self) -> None:
        """Advance one control period and publish the new tick (lock held)."""
        self.backend.advance()
        self.ticks_stepped += 1
        self.tick += 1
        self.publish_tick()

    def lockstep_watch(self) -> None:
        """Lockstep: zero the late joints after command_timeout, report, re-send."""
        now = time.monotonic()
        with self.lock:
            waited = now - self.tick_sent_at      # since the tick's first publication, not its re-sends
            if self.state == 'armed':
                missing = self.supervisor.missing(self.tick_ns)
                if missing and waited > self.p['command_timeout'] and not self.tick_zeroed:
                    self.tick_zeroed = True
                    self.ticks_late += 1
                    joints = set().union(*(self.supervisor.sources[s].joints for s in missing))
                    self.backend.zero_torque(joints)
                    self.get_logger().warning(
                        f'lockstep: no command from {", ".join(missing)} for tick t={self.backend.time:.3f} s '
                        f'within {self.p["command_timeout"] * 1e3:.0f} ms: motors of '
                        f'{", ".join(sorted(joints)) or "its joints"} at zero torque while waiting')
                if missing and waited > self.p['lockstep_timeout'] and now - self.last_late_report > self.p['lockstep_timeout']:
                    self.last_late_report = now
                    self.get_logger().error(
                        f'lockstep: late node(s) {", ".join(missing)}: tick t={self.backend.time:.3f} s '
                        f'unanswered for {waited:.1f} s')
            if now - self.published_at > self.p['resend_period']:
                self.publish_tick(resend=True)

    def realtime_tick(self) -> None:
        """One real-time period: count a late tick, supervise the sources, step (sim) and publish.

        A simulated backend calls this from a 1 / control_rate steady-clock timer
        (missed periods are skipped, never caught up); hardware from its reader
        thread (Backend.drive_periods) at each of the board's periods.
        """
        with self.lock:
            now = time.monotonic()
            self.check_link()
            if self.state == 'armed':
                if not self.supervisor.answered_all(self.tick_ns):
                    self.ticks_late += 1
                for st in self.supervisor.expired(self.backend.time, self.armed_at):
                    self.disarm(f'no commands from {st.name} for {self.p["command_timeout"] * 1e3:.0f} ms: '
                                'safe stop, call ~/arm to re-arm', safe_stop=True)
                if self.state == 'armed':
                    if self.backend.simulated:
                        self.step_and_publish()
                    else:
                        self.tick += 1
                        self.publish_tick()
                    return
            if now - self.published_at > 0.1 or not self.backend.simulated:
                self.publish_tick(resend=self.backend.simulated)

    def check_link(self) -> None:
        """Hardware: a lost link is a safe stop (lock held)."""
        up = getattr(self.backend, 'link_up', True)
        if not up and self.state == 'armed':
            self.disarm('link to the board lost: safe stop, call ~/arm once it is back', safe_stop=True)
        fault = getattr(self.backend, 'board_fault', '')
        if fault and self.state == 'armed':
            self.disarm(f'{fault}: safe stop, call ~/arm to re-arm', safe_stop=True)

    # ------------------------------------------------------------------ publishing
    def publish_tick(self, resend: bool = False) -> None:
        """Publish the sensors of the current tick (lock held or at start)."""
        # The stamp is the sample's own time: a board frame arriving between reading the
        # backend's clock and its sensors would otherwise pair one period's data with the next's stamp.
        reading = self.backend.read()
        stamp = stamp_of(reading.time)
        self.tick_ns = ns_of(stamp)
        self.published_at = time.monotonic()
        if not resend:
            self.tick_sent_at = self.published_at
            self.tick_zeroed = False
            self.sent_at[self.tick_ns] = self.tick_sent_at
            if len(self.sent_at) > 200:
                self.sent_at.popitem(last=False)
        if self.pub_clock is not None and not resend and self.tick % self.p['clock_decimation'] == 0:
            self.pub_clock.publish(ClockMsg(clock=stamp))
        fc = FootContact(left=bool(reading.contacts['left']), right=bool(reading.contacts['right']))
        fc.header.stamp = stamp
        fc.header.frame_id = 'base_link'
        self.pub_fc.publish(fc)
        effort = self.backend.applied_torque()
        js = JointState(name=list(reading.joint_names), position=reading.position.tolist(),
                        velocity=reading.velocity.tolist(),
                        effort=effort.tolist() if effort is not None else [])
        js.header.stamp = stamp
        self.pub_js.publish(js)
        if (self.backend.simulated and not resend
                and self.tick % self.p['ground_truth_decimation'] == 0):
            self.publish_ground_truth(self.backend.ground_truth(), stamp)

    def publish_ground_truth(self, truth, stamp: Time) -> None:
        odom = Odometry()
        odom.header.stamp = stamp
        odom.header.frame_id = 'odom'
        odom.child_frame_id = 'base_link'
        odom.pose.pose.position.x = float(truth.position[0])
        odom.pose.pose.position.y = float(truth.position[1])
        yaw = yaw_paper_to_ros(truth.yaw)
        odom.pose.pose.orientation.z = math.sin(yaw / 2.0)
        odom.pose.pose.orientation.w = math.cos(yaw / 2.0)
        # Twist in the child frame (base_link), as nav_msgs/Odometry specifies.
        c, s = math.cos(yaw), math.sin(yaw)
        vx, vy = float(truth.velocity[0]), float(truth.velocity[1])
        odom.twist.twist.linear.x = c * vx + s * vy
        odom.twist.twist.linear.y = -s * vx + c * vy
        odom.twist.twist.angular.z = float(truth.yaw_rate)
        self.pub_odom.publish(odom)
        lf = LegForces()
        lf.header.stamp = stamp
        lf.header.frame_id = 'odom'
        for side in ('left', 'right'):
            f = truth.leg_force_world[side]
            vec = getattr(lf, f'{side}_force')
            vec.x, vec.y = float(f[0]), float(f[1])
            setattr(lf, f'{side}_axial', float(truth.leg_force[side]))
            setattr(lf, f'{side}_stance', truth.stance == side)
        self.pub_forces.publish(lf)

    def publish_diagnostics(self) -> None:
        with self.lock:
            wall = (time.monotonic() - self.wall_start) if self.wall_start else 0.0
            rtf = (self.backend.time - self.sim_start) / wall if wall > 0 else 0.0
            values = {
                'state': self.state, 'stepping': self.p['stepping'],
                'ticks': str(self.ticks_stepped), 'ticks_late': str(self.ticks_late),
                'real_time_factor': f'{rtf:.3f}', 'time': f'{self.backend.time:.4f}',
                'latency_p50_ms': f'{self.latency.percentile(50) * 1e3:.3f}',
                'latency_p99_ms': f'{self.latency.percentile(99) * 1e3:.3f}',
                'stale_commands': str(self.stale_commands),
                'silent_sources': ','.join(self.supervisor.silent_sources()),
                **self.backend.diagnostics(),
            }
            level = DiagnosticStatus.OK
            message = self.state
            if self.state == 'safe_stop':
                level, message = DiagnosticStatus.ERROR, 'safe stop: a controller went silent'
            elif self.state == 'disarmed':
                level, message = DiagnosticStatus.WARN, 'disarmed: motors at zero torque'
        status = DiagnosticStatus(level=level, name='lls_sim: bridge', message=message,
                                  hardware_id=self.p['backend'],
                                  values=[KeyValue(key=k, value=str(v)) for k, v in values.items()])
        arr = DiagnosticArray(status=[status])
        arr.header.stamp = self.get_clock().now().to_msg()
        self.pub_diag.publish(arr)

    # ------------------------------------------------------------------ shutdown
    def on_shutdown(self) -> None:
        self.backend.drive_periods(None)   # no tick (no publish) runs once this returns
        with self.lock:
            self.backend.disarm()
            self.get_logger().info('shutdown: motors at zero torque')
            self.backend.close()


def main(args=None) -> int:
    return run_node(Bridge, 'bridge', args, startup_errors=(BackendError,))


if __name__ == '__main__':
    raise SystemExit(main())
