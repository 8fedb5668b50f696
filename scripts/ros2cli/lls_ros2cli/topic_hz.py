"""``ros2 topic hz <topic>``: the average rate over a window, printed every second.

Same statistics and output format as ros2topic's hz (itself from ROS 1):
``average rate: R`` then ``\\tmin: Xs max: Xs std dev: Xs window: N``.
"""
import math
import sys

from lls_ros2cli import graph, msg_types

DEFAULT_WINDOW_SIZE = 10000
NS_PER_S = 1e9
# How long hz waits for its topic before the 'not published yet' warning.
TOPIC_SPIN_TIME = 1.0


def add_arguments(parser):
    """Arguments of ``ros2 topic hz``."""
    from lls_ros2cli.topic_echo import non_negative_int
    graph.add_direct_node_arguments(parser, spin_default=TOPIC_SPIN_TIME)
    parser.add_argument('topic_name',
                        help="Name of the ROS topic to listen to (e.g. '/chatter')")
    parser.add_argument(
        '--window', '-w', dest='window_size', type=non_negative_int,
        default=DEFAULT_WINDOW_SIZE, metavar='WINDOW',
        help='window size, in # of messages, for calculating rate (default: %(default)s)')
    parser.add_argument('--filter', dest='filter_expr', default=None, metavar='EXPR',
                        help='only measure messages matching the specified Python expression')
    parser.add_argument('--wall-time', dest='use_wtime', action='store_true',
                        help='calculates rate using wall time which can be helpful when '
                             'clock is not published during simulation')


class RateMeter:
    """Inter-arrival times of the last ``window_size`` messages, in nanoseconds."""

    def __init__(self, window_size):
        self.window_size = window_size
        self.intervals = []
        self.last_arrival = None
        self.last_printed = None

    def add(self, arrival_ns):
        """Record a message received at ``arrival_ns``."""
        if arrival_ns <= 0:
            self.intervals.clear()
            self.last_arrival = None
            return
        if self.last_arrival is not None and arrival_ns >= self.last_arrival:
            self.intervals.append(arrival_ns - self.last_arrival)
            if len(self.intervals) > self.window_size:
                self.intervals.pop(0)
        else:
            self.intervals.clear()
        self.last_arrival = arrival_ns

    def statistics(self):
        """``(rate, min, max, std dev, n)`` (seconds), or None when not due.

        Due, as in ros2topic, once per second of message time after the first
        report point.
        """
        if not self.intervals:
            return None
        if self.last_printed is None:
            self.last_printed = self.last_arrival
            return None
        if self.last_arrival < self.last_printed + NS_PER_S:
            return None
        self.last_printed = self.last_arrival
        n = len(self.intervals)
        mean = sum(self.intervals) / n
        std_dev = math.sqrt(sum((x - mean) ** 2 for x in self.intervals) / n)
        rate = NS_PER_S / mean if mean > 0 else 0.0
        return (rate, min(self.intervals) / NS_PER_S, max(self.intervals) / NS_PER_S,
                std_dev / NS_PER_S, n)


def format_statistics(stats):
    """The two lines ros2 topic hz prints."""
    rate, min_delta, max_delta, std_dev, window = stats
    return ('average rate: %.3f\n\tmin: %.3fs max: %.3fs std dev: %.5fs window: %s'
            % (rate, min_delta, max_delta, std_dev, window))


def main(args):
    """Wait for the topic, then measure until Ctrl-C."""
    import rclpy
    from rclpy.clock import Clock, ClockType
    from rclpy.executors import ExternalShutdownException
    from rclpy.qos import qos_profile_sensor_data
    from lls_ros2cli.topic_echo import make_filter
    keep = make_filter(args.filter_expr)
    with graph.CliNode.for_args(args) as node:
        types = graph.wait_for_topic_types(node, args.topic_name, timeout=args.spin_time)
        if not types:
            print(f'WARNING: topic [{args.topic_name}] does not appear to be published yet',
                  flush=True)
            types = graph.wait_forever_for_topic_types(node, args.topic_name)
        message_class = msg_types.message_class(types[0])
        clock = Clock(clock_type=ClockType.SYSTEM_TIME) if args.use_wtime else node.get_clock()
        meter = RateMeter(args.window_size)

        def on_message(msg):
            if keep is None or keep(msg):
                meter.add(clock.now().nanoseconds)

        node.create_subscription(message_class, graph.expand_topic(node, args.topic_name),
                                 on_message, qos_profile_sensor_data)
        try:
            while rclpy.ok():
                rclpy.spin_once(node, timeout_sec=0.1)
                stats = meter.statistics()
                if stats is not None:
                    print(format_statistics(stats), flush=True)
        except ExternalShutdownException:
            pass
    sys.stdout.flush()
    return 0
