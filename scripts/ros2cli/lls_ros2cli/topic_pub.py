"""``ros2 topic pub [--once|-r RATE|-t TIMES] <topic> <type> '<yaml>'``.

The YAML is checked against the type before any ROS entity is created, so a
value that does not fit prints one error line, exits 1 and publishes nothing.
With --once/--times it waits (as the real tool) for a matching subscription
before publishing, then, for a reliable publisher, until the subscribers
acknowledged the messages (bounded), so a subscriber that is up receives them.
"""
import time

from lls_ros2cli import graph, msg_types, qos

ACK_TIMEOUT = 2.0


def add_arguments(parser):
    """Arguments of ``ros2 topic pub`` (the real tool's names and defaults)."""
    from lls_ros2cli.topic_echo import non_negative_int, positive_float
    graph.add_spin_time_argument(parser, default=1.0)
    parser.add_argument('topic_name',
                        help="Name of the ROS topic to publish to (e.g. '/chatter')")
    parser.add_argument('message_type',
                        help="Type of the ROS message (e.g. 'std_msgs/msg/String')")
    parser.add_argument(
        'values', nargs='?', default='{}',
        help='Values to fill the message with in YAML format (e.g. \'data: Hello World\'), '
             'otherwise the message will be published with default values')
    parser.add_argument('-r', '--rate', metavar='N', type=positive_float, default=1.0,
                        help='Publishing rate in Hz (default: 1)')
    parser.add_argument('-p', '--print', metavar='N', type=int, default=1, dest='print_nth',
                        help='Only print every N-th published message (default: 1)')
    group = parser.add_mutually_exclusive_group()
    group.add_argument('-1', '--once', action='store_true',
                       help='Publish one message and exit')
    group.add_argument('-t', '--times', type=non_negative_int, default=0,
                       help='Publish this number of times and then exit')
    parser.add_argument(
        '-w', '--wait-matching-subscriptions', type=non_negative_int, default=None,
        help='Wait until finding the specified number of matching subscriptions. '
             'Defaults to 1 when using "-1"/"--once"/"--times", otherwise defaults to 0.')
    parser.add_argument('--max-wait-time-secs', type=positive_float, default=None,
                        help='Maximum time in seconds to wait for matching subscriptions '
                             '(default: wait forever)')
    parser.add_argument('--keep-alive', metavar='N', type=positive_float, default=0.1,
                        help='Keep publishing node alive for N seconds after the last msg '
                             '(default: 0.1)')
    parser.add_argument('-n', '--node-name', help='Name of the created publishing node')
    qos.add_qos_arguments(parser, 'publish', 'default')


def build_message(type_name, yaml_text):
    """``(message, timestamp setters)``; RuntimeError with a one-line reason on misfit."""
    from lls_ros2cli import yaml_io
    message_class = msg_types.message_class(type_name)
    try:
        values = yaml_io.parse_yaml_values(yaml_text)
        msg = message_class()
        setters = yaml_io.set_message_fields(
            msg, values, expand_header_auto=True, expand_time_now=True)
    except ValueError as error:
        raise RuntimeError(str(error)) from None
    return msg, setters


def publish_count(args):
    """How many messages to publish (0: until Ctrl-C)."""
    return 1 if args.once else args.times


def wait_for_subscriptions(publisher, wanted, max_wait):
    """Block until ``wanted`` subscriptions match; RuntimeError after ``max_wait`` s."""
    if wanted <= 0:
        return
    print(f'Waiting for at least {wanted} matching subscription(s)...', flush=True)
    start = time.monotonic()
    while publisher.get_subscription_count() < wanted:
        if max_wait is not None and time.monotonic() - start > max_wait:
            raise RuntimeError(
                f'Timed out waiting for subscribers: Expected {wanted} subscriptions but '
                f'only got {publisher.get_subscription_count()} after {max_wait:g} seconds')
        time.sleep(0.05)


class PublishLoop:
    """The timer callback: stamp, publish, print every n-th, stop after ``count``."""

    def __init__(self, publisher, msg, setters, clock, args, done):
        self.publisher, self.msg, self.setters, self.clock = publisher, msg, setters, clock
        self.print_nth = args.print_nth
        self.count = publish_count(args)
        self.published = 0
        self.done = done

    def __call__(self):
        if self.done.done():
            return
        stamp = self.clock.now().to_msg()
        for setter in self.setters:
            setter(stamp)
        self.publisher.publish(self.msg)
        self.published += 1
        if self.print_nth and self.published % self.print_nth == 0:
            print(f'publishing #{self.published}: {self.msg!r}\n', flush=True)
        if self.count and self.published >= self.count:
            self.done.set_result(True)


def linger(node, publisher, seconds, reliable):
    """After the last message: wait for acknowledgements (reliable), then keep alive."""
    import rclpy
    from rclpy.duration import Duration
    if reliable:
        publisher.wait_for_all_acked(Duration(seconds=ACK_TIMEOUT))
    end = time.monotonic() + seconds
    while time.monotonic() < end:
        rclpy.spin_once(node, timeout_sec=max(0.0, end - time.monotonic()))


def main(args):
    """Validate, then publish at --rate until done or Ctrl-C."""
    msg, setters = build_message(args.message_type, args.values)
    import rclpy
    from rclpy.executors import ExternalShutdownException
    from rclpy.qos import QoSReliabilityPolicy
    from rclpy.task import Future
    profile = qos.profile_from_args(args)
    wanted = args.wait_matching_subscriptions
    if wanted is None:
        wanted = 1 if publish_count(args) else 0
    with graph.CliNode(args.node_name) as node:
        topic = graph.expand_topic(node, args.topic_name)
        publisher = node.create_publisher(type(msg), topic, profile)
        try:
            wait_for_subscriptions(publisher, wanted, args.max_wait_time_secs)
            print('publisher: beginning loop', flush=True)
            done = Future()
            loop = PublishLoop(publisher, msg, setters, node.get_clock(), args, done)
            node.create_timer(1.0 / args.rate, loop)
            loop()
            rclpy.spin_until_future_complete(node, done)
            linger(node, publisher, args.keep_alive,
                   profile.reliability == QoSReliabilityPolicy.RELIABLE)
        except ExternalShutdownException:
            pass
    return 0
