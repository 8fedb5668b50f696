"""``ros2 param list|get|set|describe|dump`` through the node's parameter services.

Output as ros2param's verbs print it (labels, indentation, YAML layout);
the service calls go through rclpy's own ``AsyncParameterClient``, values
are converted with ``rclpy.parameter`` (``get_parameter_value`` for
``set``, ``parameter_value_to_python`` for ``dump``), as ros2param does.
"""
import faulthandler
import re
import sys
import time

from lls_ros2cli import graph

SERVICE_TIMEOUT = 5.0
#: A param verb's every wait is bounded (discovery, the services, the call: about 40 s at most); past
#: this the command is stuck below Python (rclpy's init or shutdown, DDS), and it exits 1 with every
#: thread's traceback on stderr instead of hanging its caller (a CI run once saw `param set` hang 60 s).
#: A ``--timeout`` given adds to it.
VERB_DEADLINE = 45.0
# rcl_interfaces/msg/ParameterType -> (ros2 param get label, value field), as ros2param prints.
GET_LABELS = {
    1: ('Boolean value is:', 'bool_value'),
    2: ('Integer value is:', 'integer_value'),
    3: ('Double value is:', 'double_value'),
    4: ('String value is:', 'string_value'),
    5: ('Byte values are:', 'byte_array_value'),
    6: ('Boolean values are:', 'bool_array_value'),
    7: ('Integer values are:', 'integer_array_value'),
    8: ('Double values are:', 'double_array_value'),
    9: ('String values are:', 'string_array_value'),
}
NOT_SET_LABEL = 'Parameter not set.'
# ros2param.api.get_parameter_type_string
TYPE_NAMES = {0: 'not set', 1: 'boolean', 2: 'integer', 3: 'double', 4: 'string',
              5: 'byte array', 6: 'boolean array', 7: 'integer array', 8: 'double array',
              9: 'string array'}


def add_arguments(parser):
    """Sub-verbs of ``ros2 param`` (ros2param's arguments)."""
    sub = parser.add_subparsers(dest='param_verb', metavar='Commands', title='Commands')
    sub.required = True
    listing = _sub_verb(sub, 'list', 'Output a list of available parameters', list_main,
                        node_optional=True)
    listing.add_argument('--filter', nargs=1,
                         help='Only parameters matching the regex expression will be showed. '
                              'Supports `re` regex syntax.')
    listing.add_argument('--param-prefixes', nargs='+', default=[],
                         help='Only list parameters with the provided prefixes')
    listing.add_argument('--param-type', action='store_true',
                         help='Print parameter types with parameter names')
    get = _sub_verb(sub, 'get', 'Get parameter', get_main)
    get.add_argument('parameter_name', help='Name of the parameter')
    get.add_argument('--hide-type', action='store_true', help='Hide the type information')
    put = _sub_verb(sub, 'set', 'Set parameter', set_main)
    put.add_argument('parameter_name', help='Name of the parameter')
    put.add_argument('value', help='Value of the parameter')
    describe = _sub_verb(sub, 'describe',
                         'Show descriptive information about declared parameters',
                         describe_main)
    describe.add_argument('parameter_names', nargs='+', help='Names of the parameters')
    _sub_verb(sub, 'dump', 'Show all of the parameters of a node in a YAML file format',
              dump_main)


def _sub_verb(sub, name, help_text, function, node_optional=False):
    parser = sub.add_parser(name, help=help_text, description=help_text)
    graph.add_strategy_arguments(parser)
    parser.add_argument('node_name', nargs='?' if node_optional else None,
                        help='Name of the ROS node')
    parser.add_argument('--include-hidden-nodes', action='store_true',
                        help='Consider hidden nodes as well')
    parser.add_argument('--timeout', metavar='N', type=int, default=1,
                        help='Wait for N seconds until node becomes available '
                             '(default %(default)s sec)')
    parser.set_defaults(_param_main=function)
    return parser


def main(args):
    """Dispatch to the chosen sub-verb, under :data:`VERB_DEADLINE`."""
    faulthandler.dump_traceback_later(VERB_DEADLINE + getattr(args, 'timeout', 0), exit=True, file=sys.stderr)
    try:
        return args._param_main(args)
    finally:
        faulthandler.cancel_dump_traceback_later()


def absolute_node_name(node_name):
    """``'talker'`` -> ``'/talker'`` (ros2node.api.get_absolute_node_name)."""
    return node_name if node_name.startswith('/') else '/' + node_name


def node_names(node, include_hidden):
    """The full names of the nodes in the graph."""
    return sorted(set(graph.full_node_names(node, include_hidden)))


def wait_for_node(node, full_name, args):
    """True once ``full_name`` is in the graph (:func:`lookup_done` says when to give up)."""
    import rclpy
    start = time.monotonic()
    while not _node_seen(node, full_name, args.include_hidden_nodes):
        if lookup_done(time.monotonic() - start, args.timeout,
                       lambda: graph.all_local_participants_known(node)):
            return False
        rclpy.spin_once(node, timeout_sec=graph.POLL_PERIOD)
    return True


def lookup_done(elapsed, timeout, participants_known):
    """True when a node not seen after ``elapsed`` s is not there.

    ros2param waits ``--timeout`` s (default 1) on the daemon's warm graph;
    without a daemon discovery itself can take that long, so at least
    graph.FIND_DEADLINE is waited. Past it the lookup goes on while a
    participant bound on this machine is still unknown
    (``participants_known()`` False: under load its announcement can come
    later still; a CI run once gave "Node not found" for a node that was
    running), up to graph.DISCOVERY_LIMIT.
    """
    if elapsed < max(timeout, graph.FIND_DEADLINE):
        return False
    if elapsed >= max(timeout, graph.DISCOVERY_LIMIT):
        return True
    return participants_known() is not False


def _node_seen(node, full_name, include_hidden):
    """``full_name`` is named in the graph, or all of its parameter services are.

    Node names come from ``ros_discovery_info``, the services from DDS
    endpoint discovery. On a loaded machine either can come seconds after
    the other (a CI run once found the services of a node but not its name
    within 6.4 s); either one shows that the node is there to be asked.
    """
    if full_name in node_names(node, include_hidden):
        return True
    services = {name for name, _ in node.get_service_names_and_types()}
    return all(f'{full_name}/{suffix}' in services for suffix in graph.PARAMETER_SERVICES)


def parameter_client(node, full_name):
    """rclpy's AsyncParameterClient for ``full_name``, its services waited for."""
    from rclpy.parameter_client import AsyncParameterClient
    client = AsyncParameterClient(node, full_name)
    if not client.wait_for_services(timeout_sec=SERVICE_TIMEOUT):
        raise RuntimeError('Wait for service timed out waiting for '
                           f'parameter services for node {full_name}')
    return client


def call(node, full_name, future):
    """The response of a parameter service call (RuntimeError if none came)."""
    import rclpy
    rclpy.spin_until_future_complete(node, future, timeout_sec=SERVICE_TIMEOUT)
    response = future.result() if future.done() else None
    if response is None:
        reason = future.exception() if future.done() else 'no response'
        raise RuntimeError(f'Exception while calling service of node {full_name}: {reason}')
    return response


class _TargetNode:
    """``with _TargetNode(args) as (node, full_name):`` the CLI node, the remote node found."""

    def __init__(self, args):
        self.args = args
        self.cli = graph.CliNode.for_args(args)

    def __enter__(self):
        node = self.cli.__enter__()
        full_name = absolute_node_name(self.args.node_name)
        if not wait_for_node(node, full_name, self.args):
            self.cli.__exit__(None, None, None)
            raise RuntimeError('Node not found')
        return node, full_name

    def __exit__(self, *exc):
        return self.cli.__exit__(*exc)


def list_main(args):
    """``ros2 param list [node]``: two-space-indented sorted names (per node without one)."""
    regex = re.compile(args.filter[0]) if args.filter else None
    with graph.CliNode.for_args(args) as node:
        if args.node_name:
            full_name = absolute_node_name(args.node_name)
            if not wait_for_node(node, full_name, args):
                return 'Node not found'
            targets = [full_name]
        else:
            graph.settle(node, args.spin_time)
            targets = node_names(node, args.include_hidden_nodes)
        for full_name in targets:
            client = parameter_client(node, full_name)
            result = call(node, full_name, client.list_parameters(args.param_prefixes)).result
            names = [n for n in sorted(result.names) if regex is None or regex.match(n)]
            if not args.node_name and names:
                print(f'{full_name}:')
            types = {}
            if args.param_type and names:
                response = call(node, full_name, client.describe_parameters(names))
                types = {d.name: TYPE_NAMES.get(d.type, str(d.type))
                         for d in response.descriptors}
            for name in names:
                print(f'  {name} (type: {types[name]})' if args.param_type else f'  {name}')
    return 0


def get_main(args):
    """``ros2 param get <node> <name>``: ``Double value is: 20.0``, ``String values are: [...]``."""
    with _TargetNode(args) as (node, full_name):
        client = parameter_client(node, full_name)
        response = call(node, full_name, client.get_parameters([args.parameter_name]))
    if not response.values:
        return 'Parameter not set'
    value = response.values[0]
    if value.type == 0:
        label, content = NOT_SET_LABEL, None
    elif value.type in GET_LABELS:
        label, field = GET_LABELS[value.type]
        content = getattr(value, field)
        if value.type in (5, 6, 7, 8, 9):
            content = list(content)
    else:
        return f"Unknown parameter type '{value.type}'"
    if args.hide_type:
        print(content)
    elif content is None:
        print(label)
    else:
        print(label, content)
    return 0


def set_main(args):
    """``ros2 param set <node> <name> <value>`` (value typed as rclpy guesses it from YAML)."""
    from rcl_interfaces.msg import Parameter as ParameterMsg
    from rclpy.parameter import get_parameter_value
    parameter = ParameterMsg(name=args.parameter_name,
                             value=get_parameter_value(string_value=args.value))
    with _TargetNode(args) as (node, full_name):
        client = parameter_client(node, full_name)
        response = call(node, full_name, client.set_parameters([parameter]))
    result = response.results[0]
    reason = f': {result.reason}' if result.reason else ''
    if result.successful:
        print('Set parameter successful' + reason)
        return 0
    return 'Setting parameter failed' + reason


def describe_text(descriptor):
    """The lines ros2param's describe prints for one ParameterDescriptor."""
    lines = [f'Parameter name: {descriptor.name}',
             f'  Type: {TYPE_NAMES.get(descriptor.type, str(descriptor.type))}']
    if descriptor.description:
        lines.append(f'  Description: {descriptor.description}')
    lines.append('  Constraints:')
    if descriptor.read_only:
        lines.append('    Read only: true')
    ranges = list(descriptor.floating_point_range) + list(descriptor.integer_range)
    if ranges:
        lines.append(f'    Min value: {ranges[0].from_value}')
        lines.append(f'    Max value: {ranges[0].to_value}')
        if ranges[0].step:
            lines.append(f'    Step: {ranges[0].step}')
    if descriptor.additional_constraints:
        lines.append(f'    Additional constraints: {descriptor.additional_constraints}')
    return '\n'.join(lines)


def describe_main(args):
    """``ros2 param describe <node> <name>...`` (nothing for undeclared names, as ros2param)."""
    with _TargetNode(args) as (node, full_name):
        client = parameter_client(node, full_name)
        response = call(node, full_name, client.describe_parameters(args.parameter_names))
    for descriptor in response.descriptors:
        print(describe_text(descriptor))
    return 0


def nest(parameters):
    """``{'a.b': 1}`` -> ``{'a': {'b': 1}}`` (the '.' separator, as ros2param's dump)."""
    from rclpy.parameter import PARAMETER_SEPARATOR_STRING
    tree = {}
    for name, value in parameters:
        *parents, leaf = name.split(PARAMETER_SEPARATOR_STRING)
        branch = tree
        for part in parents:
            branch = branch.setdefault(part, {})
        branch[leaf] = value
    return tree


def dump_main(args):
    """``ros2 param dump <node>``: ``/node: {ros__parameters: {...}}`` as YAML on stdout."""
    import yaml
    from rclpy.parameter import parameter_value_to_python
    with _TargetNode(args) as (node, full_name):
        client = parameter_client(node, full_name)
        names = sorted(call(node, full_name, client.list_parameters()).result.names)
        response = call(node, full_name, client.get_parameters(names))
    values = [parameter_value_to_python(value) for value in response.values]
    document = {full_name: {'ros__parameters': nest(zip(names, values))}}
    print(yaml.dump(document, default_flow_style=False))
    return 0
