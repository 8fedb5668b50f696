"""``ros2 param list|get|set <node> [name] [value]`` through the node's parameter services."""
from lls_ros2cli import graph

SERVICE_TIMEOUT = 5.0
TYPE_LABELS = {  # rcl_interfaces/msg/ParameterType -> (label, value field)
    1: ('Boolean', 'bool_value'), 2: ('Integer', 'integer_value'),
    3: ('Double', 'double_value'), 4: ('String', 'string_value'),
    5: ('Byte array', 'byte_array_value'), 6: ('Boolean array', 'bool_array_value'),
    7: ('Integer array', 'integer_array_value'), 8: ('Double array', 'double_array_value'),
    9: ('String array', 'string_array_value'),
}


def add_arguments(parser):
    """Sub-verbs of ``ros2 param``."""
    sub = parser.add_subparsers(dest='param_verb', metavar='Commands', title='Commands')
    sub.required = True
    listing = sub.add_parser('list', help='Output a list of available parameters')
    listing.add_argument('node_name', help='Name of the ROS node')
    listing.add_argument('--filter', help='Only list parameters whose name starts with this')
    listing.set_defaults(_param_main=list_main)
    get = sub.add_parser('get', help='Get parameter')
    get.add_argument('node_name', help='Name of the ROS node')
    get.add_argument('parameter_name', help='Name of the parameter')
    get.add_argument('--hide-type', action='store_true',
                     help='Hide the type information')
    get.set_defaults(_param_main=get_main)
    put = sub.add_parser('set', help='Set parameter')
    put.add_argument('node_name', help='Name of the ROS node')
    put.add_argument('parameter_name', help='Name of the parameter')
    put.add_argument('value', help='Value of the parameter (YAML)')
    put.set_defaults(_param_main=set_main)
    for sub_parser in (listing, get, put):
        graph.add_spin_time_argument(sub_parser)


def main(args):
    """Dispatch to the chosen sub-verb."""
    return args._param_main(args)


def call_service(node, service_type, service_name, request):
    """Call and wait for the response; RuntimeError if the node does not answer."""
    import rclpy
    client = node.create_client(service_type, service_name)
    if not client.wait_for_service(timeout_sec=SERVICE_TIMEOUT):
        raise RuntimeError('Node not found')
    future = client.call_async(request)
    rclpy.spin_until_future_complete(node, future, timeout_sec=SERVICE_TIMEOUT)
    if not future.done() or future.result() is None:
        raise RuntimeError(f"Exception while calling service of node '{service_name}'")
    return future.result()


def node_service(node_name, service):
    """``/node/list_parameters`` etc."""
    return '/' + node_name.strip('/') + '/' + service


def list_main(args):
    """Two-space-indented, sorted parameter names (as ``ros2 param list /node``)."""
    from rcl_interfaces.srv import ListParameters
    with graph.CliNode() as node:
        response = call_service(node, ListParameters,
                                node_service(args.node_name, 'list_parameters'),
                                ListParameters.Request())
    for name in sorted(response.result.names):
        if not args.filter or name.startswith(args.filter):
            print(f'  {name}')
    return 0


def value_text(value):
    """``'Integer value is: 3'`` style text of a ParameterValue."""
    if value.type not in TYPE_LABELS:
        return 'Parameter not set.'
    label, field = TYPE_LABELS[value.type]
    content = getattr(value, field)
    if value.type in (5, 6, 7, 8, 9):
        content = list(content)
    return f'{label} value is: {content}'


def get_main(args):
    """``ros2 param get <node> <name>``."""
    from rcl_interfaces.srv import GetParameters
    with graph.CliNode() as node:
        response = call_service(node, GetParameters,
                                node_service(args.node_name, 'get_parameters'),
                                GetParameters.Request(names=[args.parameter_name]))
    if not response.values:
        return 'Parameter not set.'
    text = value_text(response.values[0])
    if args.hide_type and ' value is: ' in text:
        text = text.split(' value is: ', 1)[1]
    print(text)
    return 0


def parameter_value(text):
    """A ParameterValue from YAML text, typed as rclpy would (int, float, str, ...)."""
    import yaml
    from rclpy.parameter import Parameter
    try:
        value = yaml.safe_load(text)
    except yaml.YAMLError:
        value = text
    if value is None:
        value = text
    try:
        return Parameter('value', value=value).get_parameter_value()
    except (TypeError, ValueError):
        return Parameter('value', value=str(text)).get_parameter_value()


def set_main(args):
    """``ros2 param set <node> <name> <value>``."""
    from rcl_interfaces.msg import Parameter as ParameterMsg
    from rcl_interfaces.srv import SetParameters
    request = SetParameters.Request(parameters=[
        ParameterMsg(name=args.parameter_name, value=parameter_value(args.value))])
    with graph.CliNode() as node:
        response = call_service(node, SetParameters,
                                node_service(args.node_name, 'set_parameters'), request)
    result = response.results[0]
    if result.successful:
        print('Set parameter successful' + (f': {result.reason}' if result.reason else ''))
        return 0
    return 'Setting parameter failed' + (f': {result.reason}' if result.reason else '')
