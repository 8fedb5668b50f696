"""``ros2 lifecycle <get|set|list|nodes>``: a managed node's state and transitions, as ros2lifecycle prints them.

* ``get [node]``: ``inactive [2]`` (with ``/node: `` before it for every lifecycle node when none is named);
  a name without the leading '/' gets one, as ros2lifecycle's get does;
* ``set <node> <transition>``: by label or id; ``Transitioning successful``, or ``Transitioning failed`` on
  stderr (exit status 0, as ros2lifecycle); an unknown transition lists the available ones;
* ``list <node> [-a]``: the available transitions (``-a``: the whole transition graph), each
  ``- label [id]``, then ``\\tStart: state`` and ``\\tGoal: state``;
* ``nodes``: the nodes that offer ``~/get_state`` (lifecycle_msgs/srv/GetState).

The services are lifecycle_msgs' ``~/get_state``, ``~/change_state``, ``~/get_available_transitions`` and
``~/get_transition_graph``.
"""
import sys

from lls_ros2cli import graph
from lls_ros2cli.param import absolute_node_name, call, node_names, wait_for_node

GET_STATE_TYPE = 'lifecycle_msgs/srv/GetState'


def add_arguments(parser):
    sub = parser.add_subparsers(dest='lifecycle_verb', metavar='Commands', title='Commands')
    sub.required = True
    get = sub.add_parser('get', help='Get lifecycle state')
    _common(get)
    get.add_argument('node_name', nargs='?', help='Name of the ROS node')
    get.set_defaults(_lifecycle_main=get_main)
    set_ = sub.add_parser('set', help='Trigger lifecycle state transition')
    _common(set_)
    set_.add_argument('node_name', help='Name of the ROS node')
    set_.add_argument('transition', help='The lifecycle transition')
    set_.set_defaults(_lifecycle_main=set_main)
    list_ = sub.add_parser('list', help='Output a list of available transitions')
    _common(list_)
    list_.add_argument('node_name', help='Name of the ROS node')
    list_.add_argument('-a', '--all', action='store_true', help='Display all existing transitions')
    list_.set_defaults(_lifecycle_main=list_main)
    nodes = sub.add_parser('nodes', help='Output a list of nodes with lifecycle')
    _common(nodes)
    nodes.add_argument('-a', '--all', action='store_true', help='Display all nodes even hidden ones')
    nodes.add_argument('-c', '--count-nodes', action='store_true',
                       help='Only display the number of nodes discovered')
    nodes.set_defaults(_lifecycle_main=nodes_main)


def _common(parser):
    graph.add_strategy_arguments(parser)
    parser.add_argument('--include-hidden-nodes', action='store_true', help='Consider hidden nodes as well')
    parser.set_defaults(timeout=1.0)


def main(args):
    return args._lifecycle_main(args)


def lifecycle_nodes(node, include_hidden=False):
    """Full names of the nodes serving ``~/get_state`` with lifecycle_msgs' type, sorted."""
    out = []
    for name in node_names(node, include_hidden):
        namespace, _, base = name.rpartition('/')
        try:
            services = dict(node.get_service_names_and_types_by_node(base, namespace or '/'))
        except Exception:  # noqa: BLE001 (rclpy's NodeNameNonExistentError: the node just left)
            continue
        if GET_STATE_TYPE in services.get(f'{name}/get_state', ()):
            out.append(name)
    return sorted(out)


def _request(node, full_name, service, srv_type, request):
    client = node.create_client(srv_type, f'{full_name}/{service}')
    if not client.wait_for_service(timeout_sec=5.0):
        raise RuntimeError(f"Exception while calling service of node '{full_name}': "
                           f'{full_name}/{service} not available')
    return call(node, full_name, client.call_async(request))


def get_state(node, full_name):
    from lifecycle_msgs.srv import GetState
    return _request(node, full_name, 'get_state', GetState, GetState.Request()).current_state


def transitions(node, full_name, whole_graph=False):
    from lifecycle_msgs.srv import GetAvailableTransitions
    service = 'get_transition_graph' if whole_graph else 'get_available_transitions'
    return _request(node, full_name, service, GetAvailableTransitions,
                    GetAvailableTransitions.Request()).available_transitions


def get_main(args):
    with graph.CliNode.for_args(args) as node:
        graph.settle(node, args.spin_time)
        names = lifecycle_nodes(node, args.include_hidden_nodes)
        if args.node_name:
            full = absolute_node_name(args.node_name)
            if full not in node_names(node, args.include_hidden_nodes):
                return 'Node not found'
            names = [full]
        states = {name: get_state(node, name) for name in names}
    for name in sorted(states):
        prefix = '' if args.node_name else f'{name}: '
        print(f'{prefix}{states[name].label} [{states[name].id}]')
    return 0


def set_main(args):
    with graph.CliNode.for_args(args) as node:
        if not wait_for_node(node, args.node_name, args):
            return 'Node not found'
        available = transitions(node, args.node_name)
        chosen = next((t.transition for t in available if t.transition.label == args.transition), None)
        if chosen is None:
            chosen = next((t.transition for t in available if str(t.transition.id) == args.transition), None)
        if chosen is None:
            return 'Unknown transition requested, available ones are:' + ''.join(
                f'\n- {t.transition.label} [{t.transition.id}]' for t in available)
        from lifecycle_msgs.srv import ChangeState
        ok = _request(node, args.node_name, 'change_state', ChangeState,
                      ChangeState.Request(transition=chosen)).success
    if ok:
        print('Transitioning successful')
    else:
        print('Transitioning failed', file=sys.stderr)
    return 0


def list_main(args):
    with graph.CliNode.for_args(args) as node:
        full = absolute_node_name(args.node_name)
        if not wait_for_node(node, full, args):
            return 'Node not found'
        available = transitions(node, full, whole_graph=args.all)
    for t in available:
        print(f'- {t.transition.label} [{t.transition.id}]\n\tStart: {t.start_state.label}\n'
              f'\tGoal: {t.goal_state.label}')
    return 0


def nodes_main(args):
    with graph.CliNode.for_args(args) as node:
        graph.settle(node, args.spin_time)
        names = lifecycle_nodes(node, args.all)
    if args.count_nodes:
        print(len(names))
    elif names:
        print(*names, sep='\n')
    return 0
