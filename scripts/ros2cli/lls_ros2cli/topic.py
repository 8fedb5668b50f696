"""``ros2 topic <list|echo|hz|pub|info|type>``: argument parsing and the simple sub-verbs.

echo, hz and pub live in topic_echo.py, topic_hz.py and topic_pub.py.
"""
from lls_ros2cli import graph, topic_echo, topic_hz, topic_pub

# How long `topic info` / `topic type` wait for the topic to be discovered.
TOPIC_WAIT = 5.0


def add_arguments(parser):
    """Sub-verbs of ``ros2 topic``."""
    sub = parser.add_subparsers(dest='topic_verb', metavar='Commands',
                                title='Commands')
    sub.required = True
    _add_list(sub.add_parser('list', help='Output a list of available topics'))
    for name, module, help_text in (
            ('echo', topic_echo, 'Output messages from a topic'),
            ('hz', topic_hz, 'Print the average publishing rate to screen'),
            ('pub', topic_pub, 'Publish a message to a topic')):
        verb_parser = sub.add_parser(name, help=help_text, description=help_text)
        module.add_arguments(verb_parser)
        verb_parser.set_defaults(_topic_main=module.main)
    _add_info(sub.add_parser('info', help='Print information about a topic'))
    _add_type(sub.add_parser('type', help='Print a topic\'s type'))


def _add_list(parser):
    graph.add_strategy_arguments(parser)
    parser.add_argument('-t', '--show-types', action='store_true',
                        help='Additionally show the topic type')
    parser.add_argument('-c', '--count-topics', action='store_true',
                        help='Only display the number of topics discovered')
    parser.add_argument('--include-hidden-topics', action='store_true',
                        help='Consider hidden topics as well')
    parser.add_argument('-v', '--verbose', action='store_true',
                        help='list full details about each topic')
    parser.set_defaults(_topic_main=list_main)


def _add_info(parser):
    graph.add_strategy_arguments(parser)
    parser.add_argument('topic_name', help="Name of the ROS topic to get info (e.g. '/chatter')")
    parser.add_argument('-v', '--verbose', action='store_true',
                        help='Prints detailed information like the node name, node namespace, '
                             'topic type, GUID and QoS Profile of the publishers and '
                             'subscribers to this topic')
    parser.set_defaults(_topic_main=info_main)


def _add_type(parser):
    graph.add_strategy_arguments(parser)
    parser.add_argument('topic_name', help="Name of the ROS topic to get type (e.g. '/chatter')")
    parser.add_argument('--include-hidden-topics', action='store_true',
                        help='Consider hidden topics as well')
    parser.set_defaults(_topic_main=type_main)


def main(args):
    """Dispatch to the chosen sub-verb."""
    return args._topic_main(args)


def list_main(args):
    """``ros2 topic list [-t] [-c] [-v]``."""
    with graph.CliNode.for_args(args) as node:
        graph.settle(node, args.spin_time)
        topics = graph.topic_names_and_types(node, args.include_hidden_topics)
        counts = [(node.count_publishers(name), node.count_subscribers(name)) for name, _ in topics]
    if args.verbose and not args.count_topics and topics:
        print(*verbose_listing(topics, counts), sep='\n')
        return 0
    graph.print_names_and_types(topics, args.count_topics, args.show_types)
    return 0


def verbose_listing(topics, counts):
    """The lines of ``ros2 topic list -v``, as ros2topic's show_topic_info prints them: a blank line and
    'Published topics:', then ' * /name [types] N publisher(s)' for each topic with publishers; the
    same for subscribers."""
    lines = []
    for index, (title, noun) in enumerate((('Published', 'publisher'), ('Subscribed', 'subscriber'))):
        lines += ['', f'{title} topics:']
        for (name, types), count in zip(topics, (c[index] for c in counts)):
            if count:
                lines.append(f" * {name} [{', '.join(types)}] {count} {noun}{'s' if count > 1 else ''}")
    return lines


def type_main(args):
    """``ros2 topic type <topic>``: one line per type."""
    with graph.CliNode.for_args(args) as node:
        types = graph.wait_for_topic(node, args.topic_name, TOPIC_WAIT)
    if not types:
        return 1
    print('\n'.join(types))
    return 0


def info_main(args):
    """``ros2 topic info <topic> [-v]`` in the real tool's format.

    As ros2topic: ``Type: T`` (the list of types if several), the publisher
    and subscription counts, and with ``-v`` a blank line after each of
    these and each endpoint printed as rclpy's ``TopicEndpointInfo`` prints
    itself, followed by a blank line.
    """
    with graph.CliNode.for_args(args) as node:
        expanded = graph.expand_topic(node, args.topic_name)
        types = graph.wait_for_topic(node, expanded, TOPIC_WAIT)
        if not types:
            return f"Unknown topic '{args.topic_name}'"
        publishers = node.get_publishers_info_by_topic(expanded)
        subscriptions = node.get_subscriptions_info_by_topic(expanded)
    end = '\n\n' if args.verbose else '\n'
    print(f'Type: {types[0] if len(types) == 1 else types}', end=end)
    for kind, endpoints in (('Publisher', publishers), ('Subscription', subscriptions)):
        print(f'{kind} count: {len(endpoints)}', end=end)
        if args.verbose:
            for info in endpoints:
                print(info, end=end)
    return 0
