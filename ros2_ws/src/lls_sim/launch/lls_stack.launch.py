"""The LLS runner's node graph for ``ros2 launch``: the same nodes and parameter files as run_stack.sh.

    ros2 launch lls_sim lls_stack.launch.py speed:=0.9 duration:=30 mode:=realtime namespace:=r1

The nodes are lls_sim.stack_layout.GRAPH_NODES, each with its package's
config/<name>.yaml (and its profiles) and the parameters run_stack.sh sets from its options of
the same names (stack_layout.node_overrides); ``namespace`` puts the graph
under /NS, /clock included. The launch ends when the supervisor exits, after
its summary. run_stack.sh stays the orchestrator of the project's scripts
and tests (it also stops the bridge first when a node dies); this file is
for apt Jazzy users who start graphs with ros2 launch.
"""
from ament_index_python.packages import get_package_share_directory
from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument, EmitEvent, OpaqueFunction, RegisterEventHandler
from launch.event_handlers import OnProcessExit
from launch.events import Shutdown
from launch.substitutions import LaunchConfiguration
from launch_ros.actions import Node

from lls_sim.stack_layout import GRAPH_NODES, LAUNCH_ARGUMENTS, clock_topic, node_overrides


def graph(context):
    """The nodes, once the arguments are known."""
    value = {name: LaunchConfiguration(name).perform(context) for name in LAUNCH_ARGUMENTS}
    namespace = value['namespace'].strip('/')
    nodes = [Node(package=n.package, executable=n.executable, name=n.name, namespace=namespace,
                  parameters=[*(f'{get_package_share_directory(n.package)}/{c}' for c in n.configs),
                              node_overrides(n.name, float(value['speed']), float(value['duration']),
                                             value['mode'])],
                  remappings=[('/clock', clock_topic(namespace))], output='screen')
             for n in GRAPH_NODES]
    supervisor = nodes[[n.name for n in GRAPH_NODES].index('supervisor')]
    return nodes + [RegisterEventHandler(OnProcessExit(target_action=supervisor,
                                                       on_exit=[EmitEvent(event=Shutdown())]))]


def generate_launch_description():
    return LaunchDescription([DeclareLaunchArgument(name, default_value=default, description=text)
                              for name, (default, text) in LAUNCH_ARGUMENTS.items()]
                             + [OpaqueFunction(function=graph)])
