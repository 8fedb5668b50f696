"""The launch file (ros2_ws/src/lls_sim/launch/lls_stack.launch.py) starts the graph run_stack.sh starts.

Its nodes and parameters come from lls_sim.stack_layout; these tests hold that list against the
orchestrator's own start lines and options here, and, where launch_ros can be imported (an apt
Jazzy), build the launch description and look at its nodes.
"""
import ast
import importlib.util
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
RUN_STACK = (ROOT / 'scripts' / 'run_stack.sh').read_text()
LAUNCH_FILE = ROOT / 'ros2_ws' / 'src' / 'lls_sim' / 'launch' / 'lls_stack.launch.py'
OPTIONAL = {'path_follower', 'recorder'}       # started by run_stack.sh only for --course / --record


@pytest.fixture(scope='module')
def layout(ros_imports):
    from lls_sim import stack_layout
    return stack_layout


def test_the_nodes_are_run_stacks_in_its_order(layout):
    started = [m.groups() for m in re.finditer(r'^\s*start_node (\w+) (\w+) (\w+)', RUN_STACK, re.M)]
    expected = [(n.name, n.package, n.executable) for n in layout.GRAPH_NODES]
    assert [s for s in started if s[0] not in OPTIONAL] == expected


def test_each_node_has_its_parameter_file(layout):
    for node in layout.GRAPH_NODES:
        for config in node.configs:
            assert (ROOT / 'ros2_ws' / 'src' / node.package / config).is_file(), (node, config)


def test_each_override_is_a_declared_parameter_that_run_stack_sets(layout, writer):
    for node in layout.GRAPH_NODES:
        declared = {spec.name for spec in writer.node_specs(writer.NODES[node.package][node.name])}
        for name in layout.node_overrides(node.name, 0.9, 30.0, 'realtime'):
            assert name == 'use_sim_time' or name in declared, (node.name, name)
            assert f'"{name}:=' in RUN_STACK, (node.name, name)


def test_overrides_carry_the_arguments_and_refuse_a_bad_mode(layout):
    assert layout.node_overrides('bridge', 0.9, 30.0, 'realtime') == {
        'use_sim_time': True, 'backend': 'mujoco', 'stepping': 'realtime', 'start_speed': 0.9}
    assert layout.node_overrides('leg_angle_planner', 0.9, 30.0, 'realtime') == {'use_sim_time': True, 'speed': 0.9}
    assert layout.node_overrides('supervisor', 0.9, 30.0, 'lockstep') == {
        'use_sim_time': True, 'duration': 30.0, 'cmd_speed': 0.9}
    with pytest.raises(ValueError, match="mode must be 'lockstep' or 'realtime', got 'fast'"):
        layout.node_overrides('bridge', 0.9, 30.0, 'fast')
    assert (layout.clock_topic(''), layout.clock_topic('/r1/'), layout.clock_topic('a/b')) == (
        '/clock', '/r1/clock', '/a/b/clock')


def test_the_launch_file_takes_its_nodes_from_the_layout():
    tree = ast.parse(LAUNCH_FILE.read_text())
    imported = {alias.name for node in ast.walk(tree) if isinstance(node, ast.ImportFrom)
                and node.module == 'lls_sim.stack_layout' for alias in node.names}
    assert {'GRAPH_NODES', 'node_overrides', 'clock_topic'} <= imported
    literals = {node.value for node in ast.walk(tree) if isinstance(node, ast.Constant)}
    assert not literals & {'bridge', 'leg_angle_planner', 'crank_controller'}   # no second node list


def test_the_launch_description_starts_the_layouts_nodes(layout, ros_imports):
    pytest.importorskip('launch_ros', reason='launch_ros is not on PyPI; an apt Jazzy has it')
    from launch import LaunchContext
    from launch_ros.actions import Node
    spec = importlib.util.spec_from_file_location('lls_stack_launch', LAUNCH_FILE)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    description = module.generate_launch_description()
    context = LaunchContext()
    for name, (default, _) in layout.LAUNCH_ARGUMENTS.items():
        context.launch_configurations[name] = 'r1' if name == 'namespace' else default
    actions = [a for entity in description.entities if type(entity).__name__ == 'OpaqueFunction'
               for a in entity.execute(context) or ()]
    nodes = [a for a in actions if isinstance(a, Node)]
    assert [(n.node_package, n.node_executable) for n in nodes] == [
        (n.package, n.executable) for n in layout.GRAPH_NODES]
