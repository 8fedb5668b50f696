"""Unit tests of how the fallback ros2cli decides that a node is there (lls_ros2cli/param.py).

A fake graph stands in for the CLI node: the node names (``ros_discovery_info``)
and the service names (DDS endpoint discovery) arrive separately.
"""
import pytest

PARAMETER_SERVICES = ('describe_parameters', 'get_parameter_types', 'get_parameters',
                      'list_parameters', 'set_parameters', 'set_parameters_atomically')


class FakeGraph:
    def __init__(self, nodes=(), services=()):
        self.nodes = list(nodes)            # (name, namespace)
        self.services = list(services)

    def get_node_names_and_namespaces(self):
        return self.nodes

    def get_service_names_and_types(self):
        return [(name, ['rcl_interfaces/srv/Dummy']) for name in self.services]


@pytest.fixture(scope='module')
def param(ros_imports):
    from lls_ros2cli import param
    return param


def services_of(full_name, suffixes=PARAMETER_SERVICES):
    return [f'{full_name}/{suffix}' for suffix in suffixes]


def test_a_named_node_is_seen(param):
    assert param._node_seen(FakeGraph(nodes=[('crank_controller', '/')]), '/crank_controller', False)


def test_a_node_whose_name_has_not_arrived_is_seen_by_its_six_parameter_services(param):
    graph = FakeGraph(services=services_of('/crank_controller'))
    assert param._node_seen(graph, '/crank_controller', False)


def test_some_of_the_parameter_services_are_not_enough(param):
    graph = FakeGraph(services=services_of('/crank_controller', PARAMETER_SERVICES[:5]))
    assert not param._node_seen(graph, '/crank_controller', False)


def test_another_nodes_services_do_not_make_it_seen(param):
    graph = FakeGraph(nodes=[('crank', '/')], services=services_of('/crank'))
    assert not param._node_seen(graph, '/crank_controller', False)


def test_a_param_verb_stuck_past_its_deadline_exits_1_with_every_threads_traceback(ros_env):
    """A verb stuck below Python (rclpy's init or shutdown, DDS) must not hang its caller: past the deadline
    (here shortened to 0.5 s) the command exits 1 and prints where each thread was."""
    import subprocess
    import sys
    from pathlib import Path

    code = ('import time, types\n'
            'from lls_ros2cli import param\n'
            'param.VERB_DEADLINE = 0.5\n'
            'param.main(types.SimpleNamespace(timeout=0, _param_main=lambda args: time.sleep(60)))\n')
    cli = Path(__file__).resolve().parent.parent / 'scripts' / 'ros2cli'
    env = dict(ros_env, PYTHONPATH=f'{cli}:{ros_env.get("PYTHONPATH", "")}')
    proc = subprocess.run([sys.executable, '-c', code], env=env, capture_output=True, text=True, timeout=50)
    assert proc.returncode == 1
    assert proc.stderr.startswith('Timeout (0:00:00.500000)!') and 'in <lambda>' in proc.stderr, proc.stderr


def test_the_lookup_waits_its_deadline_even_when_every_participant_is_known(param):
    from lls_ros2cli import graph
    assert not param.lookup_done(graph.FIND_DEADLINE - 0.1, 1, lambda: True)
    assert param.lookup_done(graph.FIND_DEADLINE, 1, lambda: True)


def test_past_the_deadline_a_participant_still_unknown_here_is_waited_for_up_to_the_discovery_limit(param):
    from lls_ros2cli import graph
    assert not param.lookup_done(graph.FIND_DEADLINE + 0.1, 1, lambda: False)
    assert not param.lookup_done(graph.DISCOVERY_LIMIT - 0.1, 1, lambda: False)
    assert param.lookup_done(graph.DISCOVERY_LIMIT, 1, lambda: False)


def test_where_participants_cannot_be_counted_the_deadline_alone_counts(param):
    from lls_ros2cli import graph
    assert param.lookup_done(graph.FIND_DEADLINE, 1, lambda: None)


def test_a_longer_timeout_given_is_waited_whatever_discovery_says(param):
    from lls_ros2cli import graph
    timeout = int(graph.DISCOVERY_LIMIT) + 5
    assert not param.lookup_done(timeout - 0.1, timeout, lambda: True)
    assert param.lookup_done(timeout, timeout, lambda: False)
