"""``ros2 node list|info``."""
from lls_ros2cli import graph


def add_arguments(parser):
    """Sub-verbs of ``ros2 node``."""
    sub = parser.add_subparsers(dest='node_verb', metavar='Commands', title='Commands')
    sub.required = True
    listing = sub.add_parser('list', help='Output a list of available nodes')
    graph.add_spin_time_argument(listing)
    listing.add_argument('-a', '--all', action='store_true',
                         help='Display all nodes even hidden ones')
    listing.add_argument('-c', '--count-nodes', action='store_true',
                         help='Only display the number of nodes discovered')
    listing.set_defaults(_node_main=list_main)
    info = sub.add_parser('info', help='Output information about a node')
    graph.add_spin_time_argument(info)
    info.add_argument('node_name', help='Node name to request information')
    info.add_argument('--include-hidden', action='store_true',
                      help='Display hidden topics, services, and actions as well')
    info.set_defaults(_node_main=info_main)


def main(args):
    """Dispatch to the chosen sub-verb."""
    return args._node_main(args)


def list_main(args):
    """``ros2 node list [-a] [-c]``: full node names, sorted."""
    with graph.CliNode() as node:
        graph.settle(node, args.spin_time)
        names = graph.full_node_names(node, include_hidden=args.all)
    if args.count_nodes:
        print(len(names))
    else:
        for name in names:
            print(name)
    return 0


def split_node_name(full_name):
    """``'/ns/name'`` -> ``('name', '/ns')``."""
    full_name = full_name if full_name.startswith('/') else '/' + full_name
    namespace, _, name = full_name.rpartition('/')
    return name, namespace or '/'


def info_main(args):
    """``ros2 node info <node>`` in the real tool's layout."""
    from rclpy.action import graph as action_graph
    with graph.CliNode() as node:
        graph.settle(node, args.spin_time)
        full = '/' + args.node_name.lstrip('/')
        if full not in graph.full_node_names(node, include_hidden=True):
            return f'Unable to find node \'{args.node_name}\''
        name, namespace = split_node_name(full)
        sections = (
            ('Subscribers', node.get_subscriber_names_and_types_by_node(name, namespace)),
            ('Publishers', node.get_publisher_names_and_types_by_node(name, namespace)),
            ('Service Servers', node.get_service_names_and_types_by_node(name, namespace)),
            ('Service Clients', node.get_client_names_and_types_by_node(name, namespace)),
            ('Action Servers', action_graph.get_action_server_names_and_types_by_node(
                node, name, namespace)),
            ('Action Clients', action_graph.get_action_client_names_and_types_by_node(
                node, name, namespace)),
        )
        print(full)
        for title, entries in sections:
            print(f'  {title}:')
            for entry_name, types in sorted(entries):
                if args.include_hidden or not graph.is_hidden_name(entry_name):
                    print(f"    {entry_name}: {', '.join(types)}")
    return 0
