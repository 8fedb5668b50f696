"""The QoS profiles of the graph, chosen once.

- ``TICK_QOS`` for the 1 kHz control loop (/joint_states, /foot_contact,
  /<controller>/joint_commands): best effort, keep last 2. Reliable delivery
  doubles the round trip here (measured: median 760 us vs 330 us for a
  JointState ping-pong between two rclpy processes); a lost sample is
  superseded by the next tick in real time, and in lockstep the bridge
  re-sends an unanswered tick after ``resend_period``.
- ``PLAN_QOS`` for /touchdown_targets: reliable and transient-local, so a
  controller that starts late still gets the planner's initial plans.
- ``EVENT_QOS`` for /gait_events: reliable and transient-local with the last
  100 events, so a planner or supervisor whose subscription matches late
  still gets the first events (a missed touch-down would change the plans).
- ``GROUND_TRUTH_QOS`` for /ground_truth/odom and /ground_truth/leg_forces
  (sim only, 200 Hz): reliable with 10 s of history on both ends. Their
  consumers (supervisor, recorder) run at normal priority beside a 1 kHz
  path at SCHED_FIFO and can be starved for a while; with a short reliable
  history the writer overwrote what they had not acknowledged yet, the
  supervisor's speed and heading per step then depended on the load (the
  lockstep determinism test caught it).
"""
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

TICK_QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=2,
                      reliability=ReliabilityPolicy.BEST_EFFORT)
PLAN_QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=10,
                      reliability=ReliabilityPolicy.RELIABLE,
                      durability=DurabilityPolicy.TRANSIENT_LOCAL)
EVENT_QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=100,
                       reliability=ReliabilityPolicy.RELIABLE,
                       durability=DurabilityPolicy.TRANSIENT_LOCAL)
GROUND_TRUTH_QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=2000,
                              reliability=ReliabilityPolicy.RELIABLE)
