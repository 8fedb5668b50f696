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
