"""``ros2 service list|type|call``, in ros2service's output format.

``call`` prints what ros2service's requester prints::

    requester: making request: std_srvs.srv.Trigger_Request(structure_needs_at_least_one_member=0)

    response:
    std_srvs.srv.Trigger_Response(success=True, message='armed')

(the request and response as the generated message classes' ``repr``).
Unlike ros2service, a bad type, bad YAML or a field that does not fit is
one line on stderr and exit code 1 before anything is created, and a
service that exists with another type than the one given is reported
instead of waited for.
"""
import argparse
import importlib
import sys
import time

from lls_ros2cli import graph

REQUESTER_NODE_PREFIX = '_ros2cli_requester'   # ros2service: NODE_NAME_PREFIX + '_requester_'


def add_arguments(parser):
    """Sub-verbs of ``ros2 service``; ``--include-hidden-services`` as on ros2service's command."""
    parser.add_argument('--include-hidden-services', action='store_true',
                        help='Consider hidden services as well')
    sub = parser.add_subparsers(dest='service_verb', metavar='Commands', title='Commands')
    sub.required = True

    listing = sub.add_parser('list', help='Output a list of available services',
                             description='Output a list of available services')
    graph.add_strategy_arguments(listing)
    listing.add_argument('-t', '--show-types', action='store_true',
                         help='Additionally show the service type')
    listing.add_argument('-c', '--count-services', action='store_true',
                         help='Only display the number of services discovered')
    _add_hidden_argument(listing)
    listing.set_defaults(_service_main=list_main)

    kind = sub.add_parser('type', help="Output a service's type",
                          description="Output a service's type")
    graph.add_spin_time_argument(kind)
    kind.add_argument('service_name',
                      help="Name of the ROS service to get type (e.g. '/talker/list_parameters')")
    _add_hidden_argument(kind)
    kind.set_defaults(_service_main=type_main)

    call = sub.add_parser('call', help='Call a service', description='Call a service')
    call.add_argument('service_name',
                      help="Name of the ROS service to call to (e.g. '/add_two_ints')")
    call.add_argument('service_type',
                      help="Type of the ROS service (e.g. 'std_srvs/srv/Empty')")
    group = call.add_mutually_exclusive_group()
    group.add_argument('values', nargs='?', default='{}',
                       help="Values to fill the service request with in YAML format "
                            "(e.g. '{a: 1, b: 2}'), otherwise the service request will be "
                            'published with default values')
    group.add_argument('--stdin', action='store_true', help='Read values from standard input')
    call.add_argument('-r', '--rate', metavar='N', type=float,
                      help='Repeat the call at a specific rate in Hz')
    call.set_defaults(_service_main=call_main)


def _add_hidden_argument(parser):
    # SUPPRESS: given after the sub-verb it sets the flag, and it does not reset
    # the value given before the sub-verb (`ros2 service --include-hidden-services list`).
    parser.add_argument('--include-hidden-services', action='store_true',
                        default=argparse.SUPPRESS, help='Consider hidden services as well')


def main(args):
    """Dispatch to the chosen sub-verb."""
    return args._service_main(args)


def service_names_and_types(node, include_hidden):
    """``[(service, [types])]`` sorted by name (hidden ones only if asked)."""
    from rclpy.topic_or_service_is_hidden import topic_or_service_is_hidden
    pairs = sorted((name, list(types)) for name, types in node.get_service_names_and_types())
    return [(n, t) for n, t in pairs if include_hidden or not topic_or_service_is_hidden(n)]


def list_main(args):
    """``ros2 service list [-t] [-c]``."""
    with graph.CliNode.for_args(args) as node:
        graph.settle(node, args.spin_time)
        services = service_names_and_types(node, args.include_hidden_services)
    graph.print_names_and_types(services, args.count_services, args.show_types)
    return 0


def service_types(node, expanded_name):
    """The types the graph knows for ``expanded_name`` ([] if none)."""
    for name, types in node.get_service_names_and_types():
        if name == expanded_name:
            return list(types)
    return []


def type_main(args):
    """``ros2 service type <service>``: one line per type; exit 1 (silently) if unknown.

    "Unknown" is said only once discovery has settled, as for the listings: on a loaded machine a
    participant can take seconds to be seen whole, and a fixed wait then answered wrong.
    """
    import rclpy
    with graph.CliNode.for_args(args) as node:
        expanded = graph.expand_topic(node, args.service_name)
        deadline = time.monotonic() + args.spin_time
        types = service_types(node, expanded)
        while not types and time.monotonic() < deadline:
            rclpy.spin_once(node, timeout_sec=graph.POLL_PERIOD)
            types = service_types(node, expanded)
        if not types:
            graph.settle(node, args.spin_time)
            types = service_types(node, expanded)
    if not types:
        return 1
    print('\n'.join(types))
    return 0


def normalised_service_type(type_name):
    """``pkg/srv/Name`` from ``pkg/srv/Name`` or ``pkg/Name``; RuntimeError if neither."""
    parts = type_name.split('/')
    if len(parts) == 2:
        parts = [parts[0], 'srv', parts[1]]
    if len(parts) != 3 or not all(parts):
        raise RuntimeError('The passed service type is invalid')
    return '/'.join(parts)


def service_class(type_name):
    """The service class of ``pkg/srv/Name``, with ros2service's error texts."""
    package, namespace, name = normalised_service_type(type_name).split('/')
    try:
        cls = getattr(importlib.import_module(f'{package}.{namespace}'), name)
    except (AttributeError, ImportError, ValueError):
        raise RuntimeError('The passed service type is invalid') from None
    if not (hasattr(cls, 'Request') and hasattr(cls, 'Response')):
        raise RuntimeError('The passed type is not a service')
    return cls


def build_request(cls, values_text):
    """The Request filled from the YAML text; RuntimeError with one line if it does not fit."""
    from lls_ros2cli import yaml_io
    request = cls.Request()
    try:
        yaml_io.set_message_fields(request, yaml_io.parse_yaml_values(values_text))
    except ValueError as error:   # FieldError, or the YAML itself
        raise RuntimeError(str(error)) from None
    return request


def server_types(node, expanded_name):
    """The types of the servers of ``expanded_name`` (the CLI's own client left out)."""
    own = (node.get_name(), node.get_namespace())
    types = set()
    for entry in node.get_node_names_and_namespaces():
        if entry == own:
            continue
        try:
            servers = node.get_service_names_and_types_by_node(*entry)
        except Exception:  # noqa: BLE001 (rclpy's NodeNameNonExistentError: the node just left)
            continue
        for name, entry_types in servers:
            if name == expanded_name:
                types.update(entry_types)
    return sorted(types)


def wait_for_server(node, client, expanded_name, type_name):
    """Wait until the server is matched, as ros2service (forever, with its message).

    The message ``waiting for service to become available...`` comes once
    discovery has had its time (graph.ANNOUNCEMENT_PERIOD) without a match.
    A server of that name with another type only is an error, not a wait.
    """
    import rclpy
    announce_at = time.monotonic() + graph.ANNOUNCEMENT_PERIOD
    announced = False
    while not client.service_is_ready():
        types = server_types(node, expanded_name)
        if types and type_name not in types:
            raise RuntimeError(
                f"The service '{expanded_name}' has type {', '.join(types)}, "
                f'not the passed type {type_name}')
        if not announced and time.monotonic() >= announce_at:
            print('waiting for service to become available...', flush=True)
            announced = True
        rclpy.spin_once(node, timeout_sec=graph.POLL_PERIOD)


def call_main(args):
    """``ros2 service call <service> <type> [values]``."""
    import rclpy
    if args.rate is not None and args.rate <= 0:
        return 'rate must be greater than zero'
    period = 1.0 / args.rate if args.rate else None
    type_name = normalised_service_type(args.service_type)
    cls = service_class(type_name)
    request = build_request(cls, sys.stdin.read() if args.stdin else args.values)
    package, _, name = type_name.split('/')
    with graph.CliNode(f'{REQUESTER_NODE_PREFIX}_{package}_{name}') as node:
        expanded = graph.expand_topic(node, args.service_name)
        client = node.create_client(cls, expanded)
        wait_for_server(node, client, expanded, type_name)
        while True:
            print('requester: making request: %r\n' % request, flush=True)
            last_call = time.monotonic()
            future = client.call_async(request)
            rclpy.spin_until_future_complete(node, future)
            if future.result() is None:
                raise RuntimeError('Exception while calling service: %r' % future.exception())
            print('response:\n%r\n' % future.result(), flush=True)
            if period is None or not rclpy.ok():
                break
            time.sleep(max(0.0, last_call + period - time.monotonic()))
    return 0
