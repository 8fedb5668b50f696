"""``ros2 node list|info``, in ros2node's output format."""
import sys

from lls_ros2cli import graph

# ros2node's own texts (ros2node/api and verb/list.py).
DUPLICATES_WARNING = ('WARNING: Be aware that there are nodes in the graph that share an exact '
                      'name, which can have unintended side effects.')
# ``node info`` lists one node's endpoints, which a loaded machine can discover over a
# second or more: the graph must be unchanged this long before they are read.
INFO_QUIET_PERIOD = 1.0
INFO_NONUNIQUE_WARNING = ('There are {count} nodes in the graph with the exact name '
                          '"{name}". You are seeing information about only one of them.')


def add_arguments(parser):
    """Sub-verbs of ``ros2 node``."""
    sub = parser.add_subparsers(dest='node_verb', metavar='Commands', title='Commands')
    sub.required = True
    listing = sub.add_parser('list', help='Output a list of available nodes')
    graph.add_strategy_arguments(listing)
    listing.add_argument('-a', '--all', action='store_true',
                         help='Display all nodes even hidden ones')
    listing.add_argument('-c', '--count-nodes', action='store_true',
                         help='Only display the number of nodes discovered')
    listing.set_defaults(_node_main=list_main)
    info = sub.add_parser('info', help='Output information about a node')
    graph.add_strategy_arguments(info)
    info.add_argument('node_name', help='Node name to request information')
    info.add_argument('--include-hidden', action='store_true',
                      help='Display hidden topics, services, and actions as well')
    info.set_defaults(_node_main=info_main)


def main(args):
    """Dispatch to the chosen sub-verb."""
    return args._node_main(args)


def list_main(args):
    """``ros2 node list [-a] [-c]``: full node names, sorted."""
    with graph.CliNode.for_args(args) as node:
        graph.settle(node, args.spin_time)
        names = graph.full_node_names(node, include_hidden=args.all)
    if args.count_nodes:
        print(len(names))
    elif names:
        if len(set(names)) < len(names):
            print(DUPLICATES_WARNING, file=sys.stderr)
        print(*names, sep='\n')
    return 0


def split_node_name(full_name):
    """``'/ns/name'`` -> ``('name', '/ns')``."""
    full_name = full_name if full_name.startswith('/') else '/' + full_name
    namespace, _, name = full_name.rpartition('/')
    return name, namespace or '/'


def info_sections(node, name, namespace):
    """``[(title, [(name, [types])])]`` of ``ros2 node info``, in its order."""
    from rclpy.action import graph as action_graph
    return [
        ('Subscribers', node.get_subscriber_names_and_types_by_node(name, namespace)),
        ('Publishers', node.get_publisher_names_and_types_by_node(name, namespace)),
        ('Service Servers', node.get_service_names_and_types_by_node(name, namespace)),
        ('Service Clients', node.get_client_names_and_types_by_node(name, namespace)),
        ('Action Servers', action_graph.get_action_server_names_and_types_by_node(
            node, name, namespace)),
        ('Action Clients', action_graph.get_action_client_names_and_types_by_node(
            node, name, namespace)),
    ]


def info_main(args):
    """``ros2 node info <node>`` in the real tool's layout.

    As ros2node: the node's name as given, then each section's title and
    its entries indented by four spaces (an empty section prints an empty
    line); a warning on stderr if several nodes share the name. The name is
    matched as given, against full names: without its leading '/' it is not
    found, as in ros2node.
    """
    full = args.node_name
    with graph.CliNode.for_args(args) as node:
        graph.settle(node, args.spin_time, quiet=INFO_QUIET_PERIOD)
        count = graph.full_node_names(node, include_hidden=args.include_hidden).count(full)
        if count == 0:
            return f"Unable to find node '{args.node_name}'"
        if count > 1:
            print(INFO_NONUNIQUE_WARNING.format(count=count, name=full), file=sys.stderr)
        name, namespace = split_node_name(full)
        sections = info_sections(node, name, namespace)
    print(full)
    for title, entries in sections:
        print(f'  {title}:')
        lines = [f"    {entry}: {', '.join(types)}" for entry, types in sorted(entries)
                 if args.include_hidden or not graph.is_hidden_name(entry)]
        print(*lines, sep='\n')
    return 0
