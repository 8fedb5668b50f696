"""``ros2 topic echo <topic> [type]``: print each message as YAML followed by ``---``."""
from lls_ros2cli import graph, msg_types, qos

DEFAULT_TRUNCATE_LENGTH = 128
DEFAULT_DISCOVERY_TIMEOUT = 5.0
# With a type given: how long to wait for the topic's publishers (to match their QoS).
ECHO_SPIN_TIME = 1.0


def non_negative_int(text):
    """argparse type: an integer >= 0."""
    import argparse
    try:
        value = int(text)
    except ValueError:
        value = -1
    if value < 0:
        raise argparse.ArgumentTypeError('value must be non-negative integer')
    return value


def positive_float(text):
    """argparse type: a float > 0."""
    import argparse
    try:
        value = float(text)
    except ValueError:
        value = -1.0
    if value <= 0:
        raise argparse.ArgumentTypeError('value must be a positive number')
    return value


def add_arguments(parser):
    """Arguments of ``ros2 topic echo`` (the real tool's names and defaults)."""
    graph.add_strategy_arguments(parser, spin_default=ECHO_SPIN_TIME)
    parser.add_argument('topic_name',
                        help="Name of the ROS topic to listen to (e.g. '/chatter')")
    parser.add_argument('message_type', nargs='?',
                        help="Type of the ROS message (e.g. 'std_msgs/msg/String')")
    qos.add_qos_arguments(parser, 'subscribe', 'sensor_data')
    parser.add_argument(
        '--csv', action='store_true',
        help='Output all recursive fields separated by commas (e.g. for plotting)')
    parser.add_argument(
        '--field', type=str, default=None,
        help="Echo a selected field of a message. Use '.' to select sub-fields. "
             "For example, to echo the position field of a nav_msgs/msg/Odometry "
             "message: 'ros2 topic echo /odom --field pose.pose.position'")
    parser.add_argument(
        '--full-length', '-f', action='store_true',
        help='Output all elements for arrays, bytes, and string with a '
             "length > '--truncate-length', by default they are truncated "
             "after '--truncate-length' elements with '...'")
    parser.add_argument(
        '--truncate-length', '-l', type=non_negative_int, default=DEFAULT_TRUNCATE_LENGTH,
        help='The length to truncate arrays, bytes, and string to (default: %(default)s)')
    parser.add_argument('--no-arr', action='store_true',
                        help="Don't print array fields of messages")
    parser.add_argument('--no-str', action='store_true',
                        help="Don't print string fields of messages")
    parser.add_argument('--flow-style', action='store_true',
                        help='Print collections in the flow style')
    parser.add_argument(
        '--filter', dest='filter_expr',
        help='Python expression to filter messages that are printed. '
             'Expression can use Python builtins as well as m (the message).')
    parser.add_argument('--raw', action='store_true',
                        help='Echo the raw binary representation')
    parser.add_argument('--once', action='store_true',
                        help='Print the first message received and then exit.')
    parser.add_argument('--timeout', metavar='N', type=positive_float, default=None,
                        help='Set a timeout in seconds for waiting')
    parser.add_argument(
        '--discovery-timeout', metavar='SECONDS', type=positive_float,
        default=DEFAULT_DISCOVERY_TIMEOUT,
        help='(fallback only) how long to wait for the topic to appear when its type '
             'is not given (default: %(default)s)')


def parse_field_path(field):
    """``'header.stamp'`` -> ``['header', 'stamp']``; None stays None."""
    if field is None:
        return None
    parts = [part for part in field.split('.') if part]
    if not parts:
        raise RuntimeError(f"Invalid field value '{field}'")
    return parts


def select_field(msg, path):
    """The sub-message or value at ``path``; RuntimeError like the real tool."""
    value = msg
    for part in path or ():
        try:
            value = getattr(value, part)
        except AttributeError as error:
            raise RuntimeError(f"Invalid field '{'.'.join(path)}': {error}") from None
    return value


def format_value(value, args):
    """The text printed for one message (or selected field), ending with ``---``."""
    from lls_ros2cli import csv_text, yaml_io
    if not hasattr(value, 'get_fields_and_field_types'):
        return f'{value}\n---'
    truncate = None if args.full_length else args.truncate_length
    if args.csv:
        return csv_text.message_to_csv(value, truncate_length=truncate, no_arr=args.no_arr,
                                       no_str=args.no_str)
    text = yaml_io.message_to_yaml(value, truncate_length=truncate, no_arr=args.no_arr,
                                   no_str=args.no_str, flow_style=args.flow_style)
    return text + '---'


def resolve_message_class(node, args):
    """The message class: from the argument, else from the graph (waiting a little).

    Either way the topic's publishers are given a moment to be discovered,
    so that the QoS can be matched to them.
    """
    if args.message_type is not None:
        message_class = msg_types.message_class(args.message_type)
        graph.wait_for_topic(node, args.topic_name, args.spin_time)
        return message_class
    types = graph.wait_for_topic(node, args.topic_name, args.discovery_timeout)
    if not types:
        raise RuntimeError(
            f"Could not determine the type for the passed topic '{args.topic_name}': "
            f'no publisher seen within {args.discovery_timeout:g} s')
    if len(types) > 1:
        raise RuntimeError(f"Cannot echo topic '{args.topic_name}', as it contains more "
                           f"than one type: [{', '.join(types)}]")
    return msg_types.message_class(types[0])


def make_filter(expression):
    """A predicate of the message ``m`` from a --filter expression (or None)."""
    if not expression:
        return None
    code = compile(expression, '<filter>', 'eval')
    return lambda m: eval(code, {}, {'m': m})  # noqa: S307 (the user's own expression)


class Echoer:
    """The subscription callback: select, filter, print; completes once if asked."""

    def __init__(self, args, done):
        self.args = args
        self.field_path = parse_field_path(args.field)
        self.filter_fn = make_filter(args.filter_expr)
        self.done = done

    def __call__(self, msg):
        if self.args.raw:       # the serialized message (bytes): printed as Python prints bytes
            value = msg
        else:
            value = select_field(msg, self.field_path)
            if self.filter_fn is not None and not self.filter_fn(value):
                return
        print(format_value(value, self.args), flush=True)
        if self.args.once and not self.done.done():
            self.done.set_result(True)


def main(args):
    """Subscribe and print until Ctrl-C, --once or --timeout."""
    import rclpy
    from rclpy.executors import ExternalShutdownException
    from rclpy.task import Future
    parse_field_path(args.field)
    with graph.CliNode.for_args(args) as node:
        message_class = resolve_message_class(node, args)
        topic = graph.expand_topic(node, args.topic_name)
        profile = qos.subscription_profile(node, topic, args)
        done = Future()
        node.create_subscription(message_class, topic, Echoer(args, done), profile, raw=args.raw)
        if args.timeout is not None:
            node.create_timer(args.timeout, lambda: done.done() or done.set_result(True))
        try:
            rclpy.spin_until_future_complete(node, done)
        except ExternalShutdownException:
            pass
    return 0
