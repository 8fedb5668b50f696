"""The QoS profiles of the graph, chosen once.

- ``TICK_QOS`` for the streams that only observers read (/joint_states,
  /clock): best effort, keep last 2. A lost sample is superseded by the
  next one, and reliable delivery doubles the cost of a message here
  (measured: median 760 us vs 330 us for a JointState ping-pong between two
  rclpy processes). Nothing of the gait rides on them: the 1 kHz loop is on
  the board.
- ``PLAN_QOS`` for /touchdown_targets and the controllers' stance and swing
  plans: reliable and transient-local, so a node that starts late still
  gets the initial plans.
- ``EVENT_QOS`` for /foot_contact and /gait_events: reliable and
  transient-local with the last 1000 events (80 s of the gait), so a
  planner, leg odometry or supervisor whose subscription matches late
  still gets the first events (a missed touch-down would change the plans).
  A lockstep graph steps 25-55x real time here, and a match between two
  processes came 1.5 s late in a CI run: 40-80 s of robot time, which the
  last 100 did not cover (the leg odometry then had no pose of the run).
- ``ODOM_QOS`` for leg_odometry's /odom (one message per stance): reliable and
  transient-local with the last 1000 (150 s of stances), so the supervisor,
  whose subscription can match after the first stances of a short lockstep
  run (a 22 s run takes 0.4 s of wall time), still gets every pose; so does
  the path follower (its ``odom_history``), whose answers a lockstep
  planner waits for. A volatile subscriber (nav2, robot_localization)
  matches it as before and gets no history.
- ``GROUND_TRUTH_QOS`` for /ground_truth/odom and /ground_truth/leg_forces
  (sim only, 50 Hz by default): reliable with 2000 messages of history on
  both ends (40 s at 50 Hz). Their consumers (supervisor, recorder) run at
  normal priority beside a 1 kHz path at SCHED_FIFO and can be starved for
  a while; with a short reliable history the writer overwrote what they had
  not acknowledged yet, the supervisor's speed and heading per step then
  depended on the load (the lockstep determinism test caught it).
"""
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

TICK_QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=2,
                      reliability=ReliabilityPolicy.BEST_EFFORT)
PLAN_QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=10,
                      reliability=ReliabilityPolicy.RELIABLE,
                      durability=DurabilityPolicy.TRANSIENT_LOCAL)
EVENT_QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=1000,
                       reliability=ReliabilityPolicy.RELIABLE,
                       durability=DurabilityPolicy.TRANSIENT_LOCAL)
ODOM_QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=1000,
                      reliability=ReliabilityPolicy.RELIABLE,
                      durability=DurabilityPolicy.TRANSIENT_LOCAL)
GROUND_TRUTH_QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=2000,
                              reliability=ReliabilityPolicy.RELIABLE)
