"""``bridge`` node: the robot (MuJoCo or the real board) on the ROS graph, at plan rate.

``ros2 run lls_sim bridge --ros-args -p backend:=mujoco``

The 1 kHz servo is in the backend: on the board, or the same
:class:`lls_board.leg_servo.GaitServo` (the firmware's C servo) beside the MuJoCo physics. This
node only wires ROS to :class:`lls_sim.bridge.bridge_core.BridgeCore`:

- subscribes to ``/<stance_source>/stance_plan`` (lls_msgs_py/StancePlan) and
  ``/<swing_source>/swing_plan`` (lls_msgs_py/SwingPlan) and hands every plan
  to the servo;
- publishes ``/joint_states`` (sensor_msgs/JointState: left_hip, left_crank,
  right_hip, right_crank; position [rad], velocity [rad/s] from the
  encoders, effort [N m] the applied torque) at ``joint_state_rate``
  (default 200 Hz), for observers, while somebody subscribes: nothing of the
  gait depends on it;
- publishes ``/imu`` (sensor_msgs/Imu, frame ``base_link``) with each sample of a
  robot that has a yaw-rate gyro: angular_velocity.z only (orientation and
  linear acceleration not measured: their covariance[0] is -1, REP-145), while
  somebody subscribes;
- publishes ``/foot_contact`` (lls_msgs_py/FootContact) at each debounced
  contact change, stamped with the board time of its first sample;
- in simulation: ``/clock`` every ``clock_decimation`` samples (one per batch
  of samples: its newest tick) and
  ``/ground_truth/odom`` (nav_msgs/Odometry, odom -> base_link, REP-103),
  ``/ground_truth/leg_forces`` (lls_msgs_py/LegForces) every
  ``ground_truth_decimation`` samples, for analysis only (while somebody
  subscribes), and those samples in batches on ``/ground_truth/track``
  (lls_msgs_py/GroundTruthTrack: what the supervisor takes). In lockstep the
  MuJoCo backend takes only the samples these streams use
  (lls_sim.bridge.sample_schedule), and they go out while the stepping
  waits for the graph's plans, after the events, which go out at once;
- ``/diagnostics`` once a second (``diagnostics_period``; every 0.1 s while
  disarmed, so a supervisor waiting to arm learns the backend at once, and
  while stepping in lockstep, so the supervisor's summary has the counters
  at the run's end within 0.1 s): the
  bridge's state, the servo's plan counters (late, refused by reason), the link.

A lifecycle node (ros2_control's hardware interface is the model):

- *configure* builds the backend: the MuJoCo robot, or the serial port
  opened, the board's handshake and CONFIG; done at start unless
  ``configure_on_start`` is false (a failure then stops the node with one
  line, as before);
- *activate* arms: refused (the node stays inactive, the reason in its log)
  until both plan sources have sent plans for both legs;
- *deactivate* disarms, zero torque; a safe stop deactivates too;
- *cleanup* closes the backend (the port), *shutdown* disarms and closes.

``ros2 lifecycle set /bridge activate`` and ``~/arm`` (std_srvs/Trigger, the
supervisor's) both arm; ``~/disarm`` deactivates.

Safety: nothing is driven until armed, accepted once both sources have sent
plans for both legs; ``~/disarm`` stops. In real time
a source silent for ``source_timeout`` (they re-send their plans every
50 ms), a lost link or a board fault is a safe stop naming the cause; the
bridge feeds the board's host watchdog every ``supervision_period`` so a
dead or stopped bridge stops the motors within the board's watchdog time.
On shutdown the motors get zero torque first.

Stepping (``stepping``, simulation): ``lockstep`` steps the physics and the
servo as fast as it can and waits only where the graph's answer is needed
(the plans made from a touch-down, inside that period): deterministic;
``realtime`` runs the servo and the physics as a board of their own, a
child process paced to the wall clock (lls_sim.mujoco_model.simulated_board).
The serial board always runs in real time.
"""
from __future__ import annotations

import functools
import math
import time
from dataclasses import dataclass, field
from typing import Optional

from builtin_interfaces.msg import Time
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from nav_msgs.msg import Odometry
from rclpy.clock import Clock, ClockType
from rclpy.lifecycle import LifecycleNode, LifecycleState, TransitionCallbackReturn
from rosgraph_msgs.msg import Clock as ClockMsg
from sensor_msgs.msg import Imu, JointState
from std_srvs.srv import Trigger

from lls_control.contact_events import EventKind
from lls_control.conventions import yaw_paper_to_ros
from lls_control.nodes.conversions import armed_reply, foot_contact_msg, msg_to_plan, stamp_of
from lls_control.nodes.node_main import run_node
from lls_control.nodes.parameters import ParameterError, ParamSpec, declare_parameters
from lls_control.plan_handover import DEFAULT_DELAY_PERIODS
from lls_control.nodes.qos import EVENT_QOS, GROUND_TRUTH_QOS, PLAN_QOS, TICK_QOS
from lls_msgs_py.msg import FootContact, GroundTruthTrack, LegForces, StancePlan, SwingPlan
from lls_sim.bridge.backend import BackendError
from lls_sim.bridge.bridge_core import BridgeCore, BridgeParams
from lls_sim.bridge.sample_schedule import ClockTicks, SampleSchedule
from lls_sim.recording.recording_log import LOG_FIELDS, odom_row

CONTROL_PERIOD = 0.001      # the servo's period on the board and in the model [s]
LOCKSTEP_BUDGET = 0.05      # wall time one lockstep callback steps for at most [s] (then the executor runs)
#: /diagnostics while disarmed and while stepping in lockstep [s]: a supervisor waiting to arm learns
#: the backend and state at once (at ``diagnostics_period``, 1 s, every lockstep run started 1 s late),
#: and one waiting for the counters at a lockstep run's end has them within 0.1 s (1 s of wall time is
#: 10-90 s of robot time there: a 20 s run could end before its first one).
FAST_DIAGNOSTICS_PERIOD = 0.1

PARAMETERS = (
    ParamSpec('backend', 'mujoco', 'what drives the robot', choices=('mujoco', 'serial')),
    ParamSpec('stepping', 'lockstep', 'lockstep (deterministic) or realtime (paced to the wall clock)',
              choices=('lockstep', 'realtime')),
    ParamSpec('stance_source', 'crank_controller', 'node whose /<name>/stance_plan the servo executes'),
    ParamSpec('swing_source', 'swing_controller', 'node whose /<name>/swing_plan the servo executes'),
    ParamSpec('source_timeout', 0.5, 'real time: a plan source silent this long is a safe stop '
              '[s of the robot\'s clock]', 0.05, 60.0),
    ParamSpec('lockstep_timeout', 2.0, 'lockstep wait for an event\'s plans after which the late node is '
              'reported [s]', 0.01, 600.0),
    ParamSpec('plan_delay', DEFAULT_DELAY_PERIODS * CONTROL_PERIOD, 'lockstep: an event\'s plans reach the servo '
              'this long after it, a whole number of 1 ms periods [s of robot time] (the standalone loop uses '
              'the same)', 0.0, 1.0),
    ParamSpec('joint_state_rate', 200.0, '/joint_states rate for observers [Hz]', 10.0, 1000.0),
    ParamSpec('publish_period', 0.01, 'real time: how often what came from the board is published [s] '
              '(each sample keeps its own stamp; a contact change waits at most this long)', 0.001, 0.05),
    ParamSpec('supervision_period', 0.02, 'how often sources and link are checked and the board\'s host '
              'watchdog is fed [s]', 0.001, 0.1),
    ParamSpec('board_priority', 20, 'MuJoCo real time: SCHED_FIFO priority of the simulated board\'s process '
              'where allowed, as the board emulator (0: normal scheduling)', 0, 99),
    ParamSpec('start_speed', 1.0, 'the robot starts on the gait a command of this speed runs (the planner\'s '
              '\'speed\'; run_stack.sh sets both): MuJoCo\'s start state; serial: the first stance duration '
              'the board predicts [m/s]', 0.05, 10.0),
    ParamSpec('seed', 0, 'MuJoCo: random seed of the simulation', 0, 2**31 - 1),
    ParamSpec('incline', 0.0, 'MuJoCo: tilt of the running plane [rad], positive uphill along the start '
              'heading; its gaits come from the rigid-body model on that incline (docs/slopes.md)',
              -math.pi / 2, math.pi / 2),
    ParamSpec('incline_heading', 0.0, 'MuJoCo: the robot\'s start direction from the uphill fall line [rad] '
              '(0 uphill, pi downhill)', -2 * math.pi, 2 * math.pi),
    ParamSpec('climb_start', '', 'MuJoCo: \'\' (the robot of lls_description/robot.yaml), or the climbing design '
              '(30 mm crank, stance yaw hold) started on the climb feedback of its incline: \'packaged\' or a '
              'JSON file of lls_sim_run identify-climb (docs/slopes.md)'),
    ParamSpec('port', '', 'serial: the board\'s serial device (e.g. /dev/ttyUSB0)'),
    ParamSpec('baudrate', 3000000, 'serial: baud rate of the board link', 9600, 12000000),
    ParamSpec('link_timeout', 0.25, 'serial: silence after which the link is down, a safe stop '
              '[s, counted in board periods]', 0.005, 10.0),
    ParamSpec('board_watchdog', 0.2, 'serial: the board disarms when the bridge is silent this long '
              '[s of board time] (HEARTBEAT every supervision_period)', 0.02, 5.0),
    ParamSpec('ground_truth_decimation', 4, 'publish ground truth every N samples (sim only; 4: 50 Hz; a reliable publish costs ~0.8 ms here)', 1, 1000),
    ParamSpec('clock_decimation', 10, 'publish /clock every N samples (sim only; 10: 20 Hz; every node with '
              'use_sim_time receives it, and all their timers run on the steady clock)', 1, 1000),
    ParamSpec('diagnostics_period', 1.0, 'seconds between /diagnostics messages', 0.05, 60.0),
    ParamSpec('arm_on_start', False, 'arm as soon as every plan source has sent plans for both legs'),
    ParamSpec('configure_on_start', True, 'configure at start (build the backend: the MuJoCo robot, or open the '
              'port and handshake); false: wait for ros2 lifecycle set /bridge configure'),
)



#: The yaw-rate gyro's white noise variance [(rad/s)^2] of one 1 kHz sample (lls_sim.mujoco_model.sensors.GyroParams)
#: and the variance said of the axes it does not measure.
GYRO_RATE_VARIANCE = (2.4e-4 ** 2) * 1000.0
UNMEASURED_VARIANCE = 1.0e6


def gyro_imu_message() -> Imu:
    """An Imu message of a yaw-rate-only gyro: refilled with each sample's stamp and rate."""
    msg = Imu()
    msg.header.frame_id = 'base_link'
    msg.orientation_covariance[0] = -1.0            # REP-145: not measured
    msg.linear_acceleration_covariance[0] = -1.0
    msg.angular_velocity_covariance = [UNMEASURED_VARIANCE, 0.0, 0.0, 0.0, UNMEASURED_VARIANCE, 0.0,
                                       0.0, 0.0, GYRO_RATE_VARIANCE]
    return msg


def _climb_feedback(p: dict):
    """The climb feedback of the 'climb_start' parameter for the bridge's incline, or None."""
    source = p['climb_start']
    if not source:
        return None
    from lls_control.climb_feedback import load_feedback
    from lls_sim.mujoco_model.climb_identification import ClimbDesign

    if p['incline_heading'] != 0.0:
        raise ParameterError("parameter 'climb_start': the climbing design runs up the fall line only "
                             f"('incline_heading' = {p['incline_heading']!r}, allowed 0)")
    try:
        return load_feedback(source, p['incline'], ClimbDesign().crank_length)
    except (OSError, ValueError) as exc:
        raise ParameterError(f"parameters 'climb_start' = {source!r}, 'incline': {exc}") from None


@dataclass
class ObserverBatch:
    """One batch of observer samples: which streams have subscribers (asked once per batch), and
    what goes out once for the whole batch: the ground truth's rows and the newest due /clock."""

    joint_states: bool
    imu: bool
    odom: bool
    track: dict = field(default_factory=lambda: {k: [] for k in LOG_FIELDS})
    clock_stamp: Optional[Time] = None


def while_configured(callback):
    """A timer or subscription callback that does nothing once ``_release`` has dropped the backend:
    an event the executor had queued before its timer or subscription was destroyed still runs."""
    @functools.wraps(callback)
    def guarded(self, *args, **kwargs):
        if self.core is None:
            return None
        return callback(self, *args, **kwargs)
    return guarded


def sample_decimation(p: dict) -> int:
    """Control periods per observer sample (``joint_state_rate``)."""
    return max(1, int(round(1.0 / (p['joint_state_rate'] * CONTROL_PERIOD))))


def make_backend(p: dict, logger):
    """The backend named by the parameters (raises BackendError or ParameterError)."""
    decimation = sample_decimation(p)
    if p['backend'] == 'mujoco':
        from lls_control.speed_regulator import SpeedLoopParams
        lo, hi = SpeedLoopParams.low, SpeedLoopParams.high
        if not lo <= p['start_speed'] <= hi:
            raise ParameterError(f"parameter 'start_speed' = {p['start_speed']!r} is out of range: allowed "
                                 f"[{lo:g}, {hi:g}] (the speed range)")
        climb = _climb_feedback(p)
        if p['stepping'] == 'lockstep':
            from lls_sim.mujoco_model.mujoco_backend import MujocoBackend
            from lls_sim.mujoco_model.robot_params import TerrainParams
            try:
                return MujocoBackend(speed=p['start_speed'], seed=p['seed'], sample_decimation=decimation,
                                     truth_decimation=p['ground_truth_decimation'],
                                     terrain=TerrainParams(p['incline'], p['incline_heading']), climb=climb)
            except ValueError as exc:       # no gait at this incline, or not at this speed there
                raise ParameterError(f"parameters 'incline', 'start_speed': {exc}") from None
        # Real time: the servo and the physics on a "board" of their own (a child process).
        from lls_sim.mujoco_model.simulated_board import SimulatedBoardBackend, SimulatedBoardParams
        board = SimulatedBoardBackend(SimulatedBoardParams(p['start_speed'], p['seed'], decimation, CONTROL_PERIOD,
                                                           priority=p['board_priority'],
                                                           truth_decimation=p['ground_truth_decimation'],
                                                           incline=p['incline'], heading=p['incline_heading'],
                                                           climb=None if climb is None else climb.to_dict()))
        logger.info(f'simulated board (servo + physics) in process {board.pid}: {board.scheduling}')
        return board
    try:
        from lls_sim.bridge.serial_backend import SerialBackend
    except ImportError as err:
        raise BackendError(f'the serial backend is not available: {err}') from err
    if not p['port']:
        raise ParameterError("parameter 'port' is empty: the serial backend needs the board's device")
    from lls_control.gait_planner import initial_gait
    from lls_control.gait_table import GaitTable
    from lls_control.leg_servo import ServoConfig
    from lls_control.speed_regulator import SpeedLoopParams
    from lls_sim.bridge.host_session import SessionParams
    from lls_sim.bridge.link import LinkParams
    loop = SpeedLoopParams()
    gait = initial_gait(GaitTable.default(), min(max(p['start_speed'], loop.low), loop.high), loop)
    # Sent once in CONFIG: the robot's eq. (1) geometry (lls_description), the servo's default gains, and
    # the first prediction of a stance's duration (the board then measures it), the packaged table's.
    servo = ServoConfig(step_period=gait.step_period)
    params = SessionParams(watchdog=p['board_watchdog'], state_decimation=decimation,
                           link=LinkParams(silence_timeout=p['link_timeout'],
                                           nominal_period=decimation * CONTROL_PERIOD))
    return SerialBackend(p['port'], servo, baudrate=p['baudrate'], logger=logger, params=params)


class Bridge(LifecycleNode):
    """ROS wiring of a BridgeCore: plans in, samples and events out, arming services, timers; the backend's
    life as the node's lifecycle (module docstring)."""

    def __init__(self):
        super().__init__('bridge')
        self.p = declare_parameters(self, PARAMETERS)
        if self.p['backend'] == 'serial' and self.p['stepping'] == 'lockstep':
            raise ParameterError("parameter 'stepping' = 'lockstep' needs a simulated backend: "
                                 "the serial board runs in real time (allowed: 'realtime')")
        self.backend = self.core = None
        self._configure_error = None
        self._arm_refusal = ''
        self._starting = False
        self._timers = []
        self._interfaces = []
        self.create_service(Trigger, '~/arm', self.on_arm)
        self.create_service(Trigger, '~/disarm', self.on_disarm)
        self._starting = True                # a configure that fails now says why once, as the exit's line
        configured = not self.p['configure_on_start'] or self.trigger_configure() == TransitionCallbackReturn.SUCCESS
        self._starting = False
        if not configured:
            # one line and exit 1 (2 for a parameter), as run_node says
            raise self._configure_error or BackendError('configure failed (the log says why)')

    # ------------------------------------------------------------------ lifecycle
    @property
    def lifecycle_state(self) -> str:
        return self._state_machine.current_state[1]

    def on_configure(self, state: LifecycleState) -> TransitionCallbackReturn:
        """Build the backend (the port opened, the board's handshake and CONFIG) and the interfaces."""
        try:
            self.backend = make_backend(self.p, self.get_logger())
        except (BackendError, ParameterError) as err:
            self._configure_error = err
            if not self._starting:
                self.get_logger().error(f'configure failed: {err}')
            return TransitionCallbackReturn.FAILURE
        self.core = BridgeCore(self.backend, BridgeParams(
            lockstep=self.p['stepping'] == 'lockstep', stance_source=self.p['stance_source'],
            swing_source=self.p['swing_source'], source_timeout=self.p['source_timeout'],
            lockstep_timeout=self.p['lockstep_timeout'], control_period=CONTROL_PERIOD,
            plan_delay=int(round(self.p['plan_delay'] / CONTROL_PERIOD))), log=self._log)
        self.clock_ticks = ClockTicks(sample_decimation(self.p) * CONTROL_PERIOD, self.p['clock_decimation'])
        self._backlog = []
        self._diagnostics_at = -math.inf
        first = self.backend.latest()
        self.contacts = dict(first.contacts) if first is not None else {'left': False, 'right': False}
        self._make_interfaces()
        steady = Clock(clock_type=ClockType.STEADY_TIME)
        if self.core.params.lockstep:
            self._timers.append(self.create_timer(0.001, self.run_lockstep, clock=steady))
        else:   # the board (or the simulated board) runs its periods itself
            self._timers.append(self.create_timer(self.p['publish_period'], self.publish_updates, clock=steady))
        self._timers.append(self.create_timer(self.p['supervision_period'], self.supervise, clock=steady))
        self._timers.append(self.create_timer(self.p['diagnostics_period'], self.publish_diagnostics,
                                              clock=steady))
        self.publish_updates()
        plane = (f", on a plane tilted by {math.degrees(self.p['incline']):+.2f} deg, heading "
                 f"{math.degrees(self.p['incline_heading']):.1f} deg from the uphill fall line"
                 if self.p['backend'] == 'mujoco' and self.p['incline'] != 0.0 else '')
        self.get_logger().info(
            f"backend={self.p['backend']} stepping={self.p['stepping']}{plane}, plans from "
            f"{self.p['stance_source']} and {self.p['swing_source']}: disarmed (call ~/arm)")
        return TransitionCallbackReturn.SUCCESS

    def on_activate(self, state: LifecycleState) -> TransitionCallbackReturn:
        """Arm; refused (FAILURE: the node stays inactive) without both sources' plans, or by the board."""
        error = self._arm_core()
        if error:
            self.get_logger().warning(f'activate refused: {error}')
            return TransitionCallbackReturn.FAILURE
        return TransitionCallbackReturn.SUCCESS

    def on_deactivate(self, state: LifecycleState) -> TransitionCallbackReturn:
        if self.core.state == 'armed':       # a safe stop deactivates with its own reason kept
            self.core.disarm('deactivated')
        return TransitionCallbackReturn.SUCCESS

    def on_cleanup(self, state: LifecycleState) -> TransitionCallbackReturn:
        """Close the backend (the port) and drop what was built on it."""
        self._release()
        return TransitionCallbackReturn.SUCCESS

    def on_shutdown(self, state: LifecycleState = None) -> TransitionCallbackReturn:
        """Motors at zero torque first, then the backend closed (the lifecycle's shutdown, or the
        process's: node_main calls it without a state)."""
        if self.core is not None:
            self.core.disarm('shutdown')
            self.get_logger().info('shutdown: motors at zero torque')
        self._release()
        return TransitionCallbackReturn.SUCCESS

    def _release(self) -> None:
        for timer in self._timers:
            self.destroy_timer(timer)
        self._timers = []
        for entity in self._interfaces:
            destroy = self.destroy_publisher if hasattr(entity, 'publish') else self.destroy_subscription
            destroy(entity)
        self._interfaces = []
        if self.backend is not None:
            self.backend.close()
        self.backend = self.core = None

    def _log(self, level: str, text: str) -> None:
        # One call site per severity: rclpy refuses a second severity from the same line.
        logger = self.get_logger()
        if level == 'error':
            logger.error(text)
        elif level == 'warning':
            logger.warning(text)
        else:
            logger.info(text)

    # ------------------------------------------------------------------ wiring
    def _make_interfaces(self) -> None:
        """Publishers and subscriptions on the configured backend (dropped at cleanup)."""
        self.pub_js = self.create_publisher(JointState, 'joint_states', TICK_QOS)
        self.pub_imu = self.create_publisher(Imu, 'imu', TICK_QOS)
        self._imu = gyro_imu_message()
        self.pub_fc = self.create_publisher(FootContact, 'foot_contact', EVENT_QOS)
        self.pub_diag = self.create_publisher(DiagnosticArray, 'diagnostics', 10)
        self.pub_clock = self.pub_odom = self.pub_forces = self.pub_track = None
        self._odom = Odometry()
        self._odom.header.frame_id = 'odom'
        self._odom.child_frame_id = 'base_link'
        if self.backend.simulated:
            self.pub_clock = self.create_publisher(ClockMsg, '/clock', TICK_QOS)
            self.pub_odom = self.create_publisher(Odometry, 'ground_truth/odom', GROUND_TRUTH_QOS)
            self.pub_forces = self.create_publisher(LegForces, 'ground_truth/leg_forces', GROUND_TRUTH_QOS)
            self.pub_track = self.create_publisher(GroundTruthTrack, 'ground_truth/track', GROUND_TRUTH_QOS)
        subs = [self.create_subscription(StancePlan, f"{self.p['stance_source']}/stance_plan",
                                         lambda m: self.on_plan(msg_to_plan(m)), PLAN_QOS),
                self.create_subscription(SwingPlan, f"{self.p['swing_source']}/swing_plan",
                                         lambda m: self.on_plan(msg_to_plan(m)), PLAN_QOS)]
        pubs = [self.pub_js, self.pub_imu, self.pub_fc, self.pub_diag, self.pub_clock, self.pub_odom, self.pub_forces,
                self.pub_track]
        self._interfaces = [e for e in pubs if e is not None] + subs

    # ------------------------------------------------------------------ plans and arming
    @while_configured
    def on_plan(self, plan) -> None:
        self.core.on_plan(plan)
        ready = (self.p['arm_on_start'] and self.core.state == 'disarmed' and self.core.periods == 0
                 and not self.core.missing_sources())
        if ready:
            self.arm()
        if self.core.params.lockstep and self.core.waiting is not None:
            self.run_lockstep()      # the plans the stepping waits for may be complete now

    def _arm_core(self) -> str:
        """Arm the core; '' or why not (no plans yet, nobody to answer events, the board's reason)."""
        self._arm_refusal = ''
        if self.core.missing_sources():         # the core says which source has no plans yet
            try:
                self.core.arm(time.monotonic())
            except BackendError as err:
                self._arm_refusal = str(err)
                return self._arm_refusal
        matched, known = self.pub_fc.get_subscription_count(), self.count_subscribers(self.pub_fc.topic_name)
        if matched < 1:
            self._arm_refusal = ('not ready: nothing subscribes to /foot_contact yet (leg_angle_planner): '
                                 'no event would be answered')
            return self._arm_refusal
        if matched < known:     # the planner and the detector both get the first events
            self._arm_refusal = (f'not ready: /foot_contact reaches {matched} of the {known} subscribers the '
                                 'graph shows yet')
            return self._arm_refusal
        try:
            self.core.arm(time.monotonic())
        except BackendError as err:
            self._arm_refusal = str(err)
        return self._arm_refusal

    def arm(self) -> str:
        """Arm through the lifecycle (activate); '' or why not."""
        state = self.lifecycle_state
        if state == 'unconfigured':
            return 'not configured: ros2 lifecycle set /bridge configure'
        if state == 'active':
            return self._arm_core()          # armed already: the board is asked again
        if state != 'inactive':
            return f'cannot arm in lifecycle state {state}'
        if self.trigger_activate() != TransitionCallbackReturn.SUCCESS:
            return self._arm_refusal or 'activate refused'
        return ''

    def on_arm(self, _req, resp):
        error = self.arm()
        resp.success = not error
        resp.message = error or armed_reply(self.core.armed_robot, self.p['stepping'])
        return resp

    def on_disarm(self, _req, resp):
        if self.core is not None:
            self.core.disarm('disarm requested')
        if self.lifecycle_state == 'active':
            self.trigger_deactivate()
        resp.success, resp.message = True, 'disarmed: zero torque'
        return resp

    # ------------------------------------------------------------------ stepping
    @while_configured
    def run_lockstep(self) -> None:
        """Step until the graph's answer is needed or the wall budget is spent; publish what came."""
        start = time.monotonic()
        self.backend.want_samples(self.observer_schedule())
        while time.monotonic() - start < LOCKSTEP_BUDGET:
            stepped = self.core.step_lockstep(time.monotonic())
            self.publish_updates(samples=False)
            if stepped == 0 or self.core.waiting is not None:
                break
        self.publish_backlog()

    @while_configured
    def supervise(self) -> None:
        now = time.monotonic()
        self.core.supervise(now)
        fast = self.core.state == 'disarmed' or self.core.params.lockstep
        if fast and now - self._diagnostics_at >= FAST_DIAGNOSTICS_PERIOD:
            self.publish_diagnostics()
        if self.core.state == 'safe_stop' and self.lifecycle_state == 'active':
            self.trigger_deactivate()        # a safe stop leaves the node inactive: ~/arm activates again

    # ------------------------------------------------------------------ publishing
    @while_configured
    def publish_updates(self, samples: bool = True) -> None:
        update = self.backend.poll()
        for event in update.events:       # both feet's debounced state, followed event by event
            self.contacts[event.side] = event.kind == EventKind.TOUCHDOWN
            self.pub_fc.publish(foot_contact_msg(event, self.contacts))
        for refusal in update.refusals:
            self.get_logger().error(f'the servo refused {refusal.plan}: {refusal.reason.value}; '
                                    'the leg keeps its last plan', throttle_duration_sec=1.0)
        if update.samples:
            self._backlog.extend(zip(update.samples, update.truths or (None,) * len(update.samples)))
        if samples:
            self.publish_backlog()

    def publish_backlog(self) -> None:
        if self._backlog:
            samples, truths = zip(*self._backlog)
            self._backlog.clear()
            self.publish_samples(samples, truths)

    def publish_samples(self, samples, truths) -> None:
        """Samples for observers, oldest first; whether /joint_states, /imu and /ground_truth/odom have
        subscribers is asked once for the batch, not per sample. The batch's ground truth goes out
        as one /ground_truth/track message, and /clock once, at the newest of its ticks that are due
        (a lockstep batch spans the ~100 ms of robot time between two waits for plans; in real time
        a batch is ``publish_period``, shorter than a /clock tick)."""
        batch = ObserverBatch(joint_states=self.pub_js.get_subscription_count() > 0,
                              imu=self.pub_imu.get_subscription_count() > 0,
                              odom=self.pub_odom is not None and self.pub_odom.get_subscription_count() > 0)
        for sample, truth in zip(samples, truths):
            self.publish_sample(sample, truth, batch)
        if batch.track['t']:
            self.pub_track.publish(GroundTruthTrack(header=self._odom.header, **batch.track))
        if batch.clock_stamp is not None:
            self.pub_clock.publish(ClockMsg(clock=batch.clock_stamp))

    def observer_schedule(self) -> SampleSchedule:
        """The samples the observers' streams use: every one while /joint_states or /imu has a
        subscriber, else those /clock and the ground truth are due at."""
        every_one = self.pub_js.get_subscription_count() > 0 or self.pub_imu.get_subscription_count() > 0
        return SampleSchedule.of_streams(
            1 if every_one else None,
            self.p['clock_decimation'] if self.pub_clock is not None else None,
            self.p['ground_truth_decimation'] if self.pub_odom is not None else None)

    def publish_sample(self, sample, truth, batch: 'ObserverBatch') -> None:
        """One sample for observers: each stream built and sent only where it is due and somebody
        subscribes (``batch``); its stamp only made if one is. /clock and the track go out once per
        batch (:meth:`publish_samples`)."""
        clock = self.pub_clock is not None and self.clock_ticks.due(sample.time)
        truth = truth if self.pub_odom is not None else None     # the backend took it every N-th sample
        imu = batch.imu and sample.yaw_rate is not None
        if not (batch.joint_states or imu or clock or truth is not None):
            return
        stamp = stamp_of(sample.time)
        if batch.joint_states:
            js = JointState(name=list(self.backend.joint_names), position=sample.position.tolist(),
                            velocity=sample.velocity.tolist(),
                            effort=sample.effort.tolist() if sample.effort is not None else [])
            js.header.stamp = stamp
            self.pub_js.publish(js)
        if imu:
            self._imu.header.stamp = stamp
            self._imu.angular_velocity.z = sample.yaw_rate
            self.pub_imu.publish(self._imu)
        if clock:
            batch.clock_stamp = stamp
        if truth is not None:
            self.publish_ground_truth(truth, stamp, batch)

    def publish_ground_truth(self, truth, stamp: Time, batch: 'ObserverBatch') -> None:
        """/ground_truth/odom and /ground_truth/leg_forces of a TruthSample.

        One Odometry is built once and refilled (publish serialises it at once): building the
        message, with its two covariance arrays, cost as much as publishing it.
        """
        odom = self._odom
        odom.header.stamp = stamp
        odom.pose.pose.position.x = truth.x
        odom.pose.pose.position.y = truth.y
        yaw = yaw_paper_to_ros(truth.yaw)
        odom.pose.pose.orientation.z = math.sin(yaw / 2.0)
        odom.pose.pose.orientation.w = math.cos(yaw / 2.0)
        # Twist in the child frame (base_link), as nav_msgs/Odometry specifies.
        c, s = math.cos(yaw), math.sin(yaw)
        odom.twist.twist.linear.x = c * truth.vx + s * truth.vy
        odom.twist.twist.linear.y = -s * truth.vx + c * truth.vy
        odom.twist.twist.angular.z = truth.yaw_rate
        for key, value in zip(LOG_FIELDS, odom_row(odom)):  # what a subscriber of /ground_truth/odom reads
            batch.track[key].append(value)
        if batch.odom:
            self.pub_odom.publish(odom)
        if self.pub_forces.get_subscription_count() == 0:
            return
        lf = LegForces()
        lf.header.stamp = stamp
        lf.header.frame_id = 'odom'
        for side in ('left', 'right'):
            vec = getattr(lf, f'{side}_force')
            vec.x, vec.y = truth.leg_force_world[side]
            setattr(lf, f'{side}_axial', truth.leg_force[side])
            setattr(lf, f'{side}_stance', truth.stance == side)
        self.pub_forces.publish(lf)

    @while_configured
    def publish_diagnostics(self) -> None:
        self._diagnostics_at = time.monotonic()
        values = {**self.core.health(time.monotonic()), 'lifecycle': self.lifecycle_state}
        state = self.core.state
        level, message = DiagnosticStatus.OK, state
        if state == 'safe_stop':
            level, message = DiagnosticStatus.ERROR, f'safe stop: {values.get("stop_reason", "")}'
        elif state == 'disarmed':
            level, message = DiagnosticStatus.WARN, 'disarmed: motors at zero torque'
        status = DiagnosticStatus(level=level, name='lls_sim: bridge', message=message,
                                  hardware_id=self.p['backend'],
                                  values=[KeyValue(key=k, value=str(v)) for k, v in values.items()])
        arr = DiagnosticArray(status=[status])
        arr.header.stamp = self.get_clock().now().to_msg()
        self.pub_diag.publish(arr)


def main(args=None) -> int:
    return run_node(Bridge, 'bridge', args, startup_errors=(BackendError,))


if __name__ == '__main__':
    raise SystemExit(main())
