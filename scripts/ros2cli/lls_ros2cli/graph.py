"""The CLI's own ROS node and ROS-graph discovery helpers.

There is no ros2 daemon here, so every command creates a short-lived hidden
node (``_ros2cli_<pid>``, as ros2cli's DirectNode does) and waits for DDS
discovery to settle before reading the graph (:func:`settle`).
"""
import os
import time

# ros2cli's DirectNode spins 0.5 s by default (--spin-time).
DEFAULT_SPIN_TIME = 0.5
POLL_PERIOD = 0.05
QUIET_PERIOD = 0.3
# Fast DDS's periodic participant announcement (plus margin): the longest discovery wait.
ANNOUNCEMENT_PERIOD = 3.2
# How long a lookup that ends as soon as it finds its node waits: two announcement periods, so that
# one announcement lost on a loaded machine does not fail it (seen once in 8 CI runs: "Node not
# found" for a node already in the graph).
FIND_DEADLINE = 2 * ANNOUNCEMENT_PERIOD
# The longest wait for a participant whose discovery port is bound on this machine.
DISCOVERY_LIMIT = 10.0
HIDDEN_NODE_PREFIX = '_'
# What rmw_dds_common's graph cache reports for an endpoint whose node is not known yet.
UNKNOWN_NODE_NAME = '_NODE_NAME_UNKNOWN_'
# Every rclpy/rclcpp node publishes on these: their publishers' GIDs name the participants.
PARTICIPANT_TOPICS = ('/rosout', '/parameter_events')
# The parameter services of an rclpy/rclcpp node (rclpy/parameter_service.py): a node
# that has one of them has all of them, so a node seen with only some of them is one
# whose endpoints are still being discovered.
PARAMETER_SERVICES = ('describe_parameters', 'get_parameter_types', 'get_parameters',
                      'list_parameters', 'set_parameters', 'set_parameters_atomically')
# RTPS well-known ports (DDSI-RTPS 2.x, section 9.6.1.1): PB + DG * domain + d1 + PG * id
# is participant ``id``'s metatraffic unicast port; Fast DDS and Cyclone DDS both use them.
PORT_BASE, DOMAIN_GAIN, PARTICIPANT_GAIN, METATRAFFIC_UNICAST_OFFSET = 7400, 250, 2, 10
MAX_PARTICIPANTS = 120
GUID_PREFIX_BYTES = 12
PROC_NET_UDP = ('/proc/net/udp', '/proc/net/udp6')


def add_spin_time_argument(parser, default=DEFAULT_SPIN_TIME):
    """``--spin-time`` as in ros2cli (the discovery wait when no daemon runs)."""
    parser.add_argument(
        '--spin-time', type=float, default=default,
        help='Spin time in seconds to wait for discovery (default: %(default)s); '
             'the graph is read once every participant on this machine is known '
             'and the graph has been stable for a moment')


def add_direct_node_arguments(parser, spin_default=DEFAULT_SPIN_TIME):
    """ros2cli's DirectNode options: ``--spin-time`` and ``-s/--use-sim-time``."""
    add_spin_time_argument(parser, spin_default)
    parser.add_argument('-s', '--use-sim-time', action='store_true',
                        help='Enable ROS simulation time')


def add_strategy_arguments(parser, spin_default=DEFAULT_SPIN_TIME):
    """ros2cli's NodeStrategy options: the DirectNode ones and ``--no-daemon``.

    There is no daemon here: ``--no-daemon`` is accepted and changes nothing.
    """
    add_direct_node_arguments(parser, spin_default)
    parser.add_argument('--no-daemon', action='store_true',
                        help='Do not spawn nor use an already running daemon '
                             '(accepted; this fallback never uses a daemon)')


def cli_node_name():
    """The hidden name of this process's CLI node."""
    return f'{HIDDEN_NODE_PREFIX}ros2cli_{os.getpid()}'


class CliNode:
    """``with CliNode() as node:`` rclpy initialised, a hidden node, clean shutdown.

    As ros2cli's DirectNode: no parameter services, and ``use_sim_time``
    (``-s``) sets the node's ``use_sim_time`` parameter, so its clock
    follows ``/clock``. The node keeps its ``/rosout`` publisher, by which
    :func:`discovered_participants` counts this participant too.
    """

    def __init__(self, node_name=None, use_sim_time=False):
        self.node_name = node_name or cli_node_name()
        self.use_sim_time = bool(use_sim_time)
        self.node = None

    @classmethod
    def for_args(cls, args, node_name=None):
        """The CLI node for a verb's parsed arguments (``-s`` if it has one)."""
        return cls(node_name, use_sim_time=getattr(args, 'use_sim_time', False))

    def __enter__(self):
        import rclpy
        from rclpy.parameter import Parameter
        rclpy.init()
        self.node = rclpy.create_node(
            self.node_name, start_parameter_services=False,
            parameter_overrides=[Parameter('use_sim_time', value=self.use_sim_time)])
        return self.node

    def __exit__(self, exc_type, exc_value, traceback):
        import rclpy
        try:
            self.node.destroy_node()
        finally:
            if rclpy.ok():
                rclpy.shutdown()


def graph_snapshot(node):
    """A comparable picture of the graph: topics and services with types, and node names."""
    topics = tuple((n, tuple(t)) for n, t in sorted(node.get_topic_names_and_types()))
    services = tuple((n, tuple(t)) for n, t in sorted(node.get_service_names_and_types()))
    nodes = tuple(sorted(node.get_node_names_and_namespaces()))
    return topics, services, nodes


def local_participant_ids(domain_id, proc_files=PROC_NET_UDP):
    """Participant ids of ``domain_id`` that have their discovery port bound on this machine.

    Every DDS participant listens for discovery traffic on the RTPS
    well-known metatraffic unicast port of its participant id, so the bound
    UDP ports (``/proc/net/udp``) say how many participants of the domain
    run here, the CLI's own included. Returns a set of ids (empty when the
    table cannot be read).
    """
    base = PORT_BASE + DOMAIN_GAIN * domain_id + METATRAFFIC_UNICAST_OFFSET
    ids = set()
    for path in proc_files:
        try:
            with open(path, encoding='ascii') as handle:
                lines = handle.readlines()[1:]
        except OSError:
            continue
        for line in lines:
            fields = line.split()
            if len(fields) < 2 or ':' not in fields[1]:
                continue
            offset = int(fields[1].rsplit(':', 1)[1], 16) - base
            if 0 <= offset < PARTICIPANT_GAIN * MAX_PARTICIPANTS and offset % PARTICIPANT_GAIN == 0:
                ids.add(offset // PARTICIPANT_GAIN)
    return ids


def discovered_participants(node):
    """(GUID prefixes of the participants whose nodes are known, any endpoint of an unknown node).

    An endpoint's GID starts with its participant's GUID prefix; every node
    publishes ``/rosout`` and ``/parameter_events``.
    """
    prefixes, unknown = set(), False
    for topic in PARTICIPANT_TOPICS:
        for info in node.get_publishers_info_by_topic(topic):
            prefixes.add(bytes(info.endpoint_gid[:GUID_PREFIX_BYTES]))
            unknown = unknown or info.node_name == UNKNOWN_NODE_NAME
    return prefixes, unknown


def _domain_id():
    try:
        return int(os.environ.get('ROS_DOMAIN_ID', '0') or 0)
    except ValueError:
        return 0


def all_local_participants_known(node):
    """True when every participant of this domain on this machine is discovered, with its nodes.

    Its nodes must be seen whole, too: no node with only some of its
    parameter services (:func:`partly_discovered_nodes`).

    None when that cannot be told: discovery off, or no bound port found
    (another middleware, another network namespace).
    """
    if os.environ.get('ROS_AUTOMATIC_DISCOVERY_RANGE', '').upper() == 'OFF':
        return None
    expected = local_participant_ids(_domain_id())
    if not expected:
        return None
    prefixes, unknown = discovered_participants(node)
    return len(prefixes) >= len(expected) and not unknown and not partly_discovered_nodes(node)


def partly_discovered_nodes(node):
    """Full names of the nodes seen with some, not all, of their parameter services.

    A participant's nodes are named (``ros_discovery_info``) before all of
    their endpoints are discovered; on a loaded machine the rest can come
    over a second later. A node's parameter services come together or not
    at all, so a node seen with only some of them is still being discovered.
    """
    from rclpy._rclpy_pybind11 import NodeNameNonExistentError
    partial = []
    for name, namespace in node.get_node_names_and_namespaces():
        full = full_node_name(name, namespace)
        try:
            services = {service for service, _ in
                        node.get_service_names_and_types_by_node(name, namespace)}
        except NodeNameNonExistentError:   # it left the graph meanwhile
            continue
        present = sum(f'{full}/{suffix}' in services for suffix in PARAMETER_SERVICES)
        if 0 < present < len(PARAMETER_SERVICES):
            partial.append(full)
    return partial


def settle(node, spin_time=DEFAULT_SPIN_TIME, quiet=QUIET_PERIOD):
    """Wait for discovery, so that a listing shows the whole graph.

    There is no daemon holding a warm graph cache, so each command discovers
    the graph anew. Fast DDS finds the participants within 0.05-2 s; on a
    loaded machine (the lockstep graph keeps both cores busy) they come one
    by one and the last one can take over 3 s, now and then only at its next
    periodic announcement. :func:`settle_done` says when to stop waiting.
    """
    import rclpy
    start = time.monotonic()
    last = graph_snapshot(node)
    last_change = start
    while True:
        now = time.monotonic()
        if settle_done(now - start, now - last_change, lambda: all_local_participants_known(node),
                       lambda: _sees_other_nodes(node), spin_time, quiet):
            return
        rclpy.spin_once(node, timeout_sec=POLL_PERIOD)
        current = graph_snapshot(node)
        if current != last:
            last, last_change = current, time.monotonic()


def settle_done(elapsed, unchanged_for, participants_known, sees_other_nodes,
                spin_time=DEFAULT_SPIN_TIME, quiet=QUIET_PERIOD):
    """True when :func:`settle` may stop waiting, ``elapsed`` s after it began.

    It waits at least ``spin_time`` s, then until

    * every participant of the domain on this machine has been discovered,
      its nodes named (``participants_known()``: the RTPS discovery ports
      bound here against the participants seen, see
      :func:`all_local_participants_known`), and
    * the graph (nodes, topics, services) has been unchanged for ``quiet`` s
      (``unchanged_for``).

    Where participants cannot be counted (``participants_known()`` is None)
    the first condition is "some other node is seen (``sees_other_nodes()``),
    or ANNOUNCEMENT_PERIOD has passed". Past ``max(4 * spin_time,
    ANNOUNCEMENT_PERIOD)`` it stops unless a participant bound here is still
    unknown; that one is waited for up to DISCOVERY_LIMIT s (or that limit, if longer). Remote
    participants (``SUBNET`` discovery) are therefore waited for by time alone.
    """
    limit = max(4 * spin_time, ANNOUNCEMENT_PERIOD)
    if elapsed >= max(limit, DISCOVERY_LIMIT):
        return True
    if elapsed < spin_time:
        return False
    if unchanged_for < quiet and elapsed < limit:
        return False
    known = participants_known()
    if known:
        return True
    if known is None:
        return sees_other_nodes() or elapsed >= ANNOUNCEMENT_PERIOD
    return False


def _sees_other_nodes(node):
    """True once a node other than this CLI's own is in the graph."""
    own = (node.get_name(), node.get_namespace())
    return any(entry != own for entry in node.get_node_names_and_namespaces())


def is_hidden_name(name):
    """True for names with a component starting with '_' (hidden in ros2cli listings)."""
    return any(part.startswith(HIDDEN_NODE_PREFIX) for part in name.split('/') if part)


def topic_names_and_types(node, include_hidden=False):
    """``[(topic, [types])]`` sorted by name."""
    pairs = sorted((name, list(types)) for name, types in node.get_topic_names_and_types())
    if include_hidden:
        return pairs
    return [(name, types) for name, types in pairs if not is_hidden_name(name)]


def print_names_and_types(pairs, count=False, show_types=False):
    """``ros2 topic list`` / ``ros2 service list`` output: the count, or a line per name (with its types)."""
    if count:
        print(len(pairs))
        return
    for name, types in pairs:
        print(f"{name} [{', '.join(types)}]" if show_types else name)


def full_node_name(name, namespace):
    """``/namespace/name`` of a node (``/name`` in the root namespace)."""
    return namespace.rstrip('/') + '/' + name


def full_node_names(node, include_hidden=False):
    """``/namespace/name`` of every node in the graph, sorted, a name as often as nodes carry it."""
    names = sorted(full_node_name(name, namespace)
                   for name, namespace in node.get_node_names_and_namespaces())
    if include_hidden:
        return names
    return [name for name in names if not is_hidden_name(name)]


def expand_topic(node, topic):
    """The fully qualified topic name (relative names resolved against the CLI node)."""
    from rclpy.expand_topic_name import expand_topic_name
    from rclpy.validate_full_topic_name import validate_full_topic_name
    try:
        expanded = expand_topic_name(topic, node.get_name(), node.get_namespace())
        validate_full_topic_name(expanded)
    except Exception as error:  # rclpy raises several exception types here
        raise RuntimeError(f"Invalid topic name '{topic}': {error}") from None
    return expanded


def wait_for_topic_types(node, topic, timeout):
    """The types of ``topic`` once it appears in the graph; [] after ``timeout`` s."""
    expanded = expand_topic(node, topic)
    deadline = time.monotonic() + timeout
    while True:
        for name, types in node.get_topic_names_and_types():
            if name == expanded and types:
                return list(types)
        if time.monotonic() >= deadline:
            return []
        time.sleep(POLL_PERIOD)


def wait_for_topic(node, topic, timeout, spin_time=0.3):
    """Wait (up to ``timeout`` s) for ``topic``, then briefly for the rest of its endpoints."""
    types = wait_for_topic_types(node, topic, timeout)
    if types:
        settle(node, spin_time)
    return types


def wait_forever_for_topic_types(node, topic):
    """As wait_for_topic_types, but blocking until the topic appears (ros2 topic hz)."""
    while True:
        types = wait_for_topic_types(node, topic, timeout=1.0)
        if types:
            return types
