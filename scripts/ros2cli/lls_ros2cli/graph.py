"""The CLI's own ROS node and ROS-graph discovery helpers.

There is no ros2 daemon here, so every command creates a short-lived hidden
node (``_ros2cli_<pid>``, as ros2cli's DirectNode does) and waits a little
for DDS discovery before reading the graph.
"""
import os
import time

DEFAULT_SPIN_TIME = 1.0
POLL_PERIOD = 0.05
QUIET_PERIOD = 0.3
# Fast DDS's periodic participant announcement (plus margin): the longest discovery wait.
ANNOUNCEMENT_PERIOD = 3.2
HIDDEN_NODE_PREFIX = '_'


def add_spin_time_argument(parser):
    """``--spin-time`` as in ros2cli (the discovery wait when no daemon runs)."""
    parser.add_argument(
        '--spin-time', type=float, default=DEFAULT_SPIN_TIME,
        help='Spin time in seconds to wait for discovery (default: %(default)s); '
             'the graph is read once it has been stable for a moment')


def cli_node_name():
    """The hidden name of this process's CLI node."""
    return f'{HIDDEN_NODE_PREFIX}ros2cli_{os.getpid()}'


class CliNode:
    """``with CliNode() as node:`` rclpy initialised, a hidden node, clean shutdown."""

    def __init__(self, node_name=None):
        self.node_name = node_name or cli_node_name()
        self.node = None

    def __enter__(self):
        import rclpy
        rclpy.init()
        self.node = rclpy.create_node(self.node_name)
        return self.node

    def __exit__(self, exc_type, exc_value, traceback):
        import rclpy
        try:
            self.node.destroy_node()
        finally:
            if rclpy.ok():
                rclpy.shutdown()


def graph_snapshot(node):
    """A comparable picture of the graph: topics with types, and node names."""
    topics = tuple((n, tuple(t)) for n, t in sorted(node.get_topic_names_and_types()))
    nodes = tuple(sorted(node.get_node_names_and_namespaces()))
    return topics, nodes


def settle(node, spin_time=DEFAULT_SPIN_TIME, quiet=QUIET_PERIOD):
    """Wait for discovery: ``spin_time`` s, then until the graph is unchanged for ``quiet`` s.

    There is no daemon holding a warm graph cache, so this is time-based, as
    ros2cli's own ``--no-daemon`` mode (which spins 0.5 s). Fast DDS finds an
    existing participant in 0.05-0.3 s most times, but now and then only at
    that participant's next periodic announcement (up to ~3 s later): use
    ``--spin-time 3`` for a listing that must be complete. While no other
    node at all has been seen, waiting goes on up to ANNOUNCEMENT_PERIOD
    (an empty graph is more likely a slow discovery than an empty domain).
    Bounded by ``max(4 * spin_time, 3.2 s)``.
    """
    import rclpy
    start = time.monotonic()
    deadline = start + max(4 * spin_time, ANNOUNCEMENT_PERIOD)
    last = graph_snapshot(node)
    last_change = start
    while True:
        now = time.monotonic()
        if now >= deadline:
            return
        waited_enough = now - start >= spin_time and now - last_change >= quiet
        if waited_enough and (_sees_other_nodes(node) or now - start >= ANNOUNCEMENT_PERIOD):
            return
        rclpy.spin_once(node, timeout_sec=POLL_PERIOD)
        current = graph_snapshot(node)
        if current != last:
            last, last_change = current, time.monotonic()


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


def full_node_names(node, include_hidden=False):
    """``/namespace/name`` of every node in the graph, sorted."""
    names = sorted(
        (namespace.rstrip('/') + '/' + name)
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
