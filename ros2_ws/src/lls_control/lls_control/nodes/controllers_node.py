"""``controllers``: the four lls_control nodes composed in one process.

``ros2 run lls_control controllers --ros-args --params-file contact_detector.yaml ...``

The same nodes as ``contact_detector``, ``leg_angle_planner``,
``crank_controller`` and ``swing_controller`` (same names, topics and
parameters; give node-specific overrides as ``-p crank_controller:kp:=5.0``),
spun by one executor in one process, as a ROS 2 component container would.
On a 2-core machine this saves the context switches of three processes per
control tick (see benchmarks/bench_graph.py); ``run_stack.sh --composed``
uses it.
"""
from lls_control.nodes.contact_detector_node import ContactDetector
from lls_control.nodes.crank_controller_node import CrankControllerNode
from lls_control.nodes.leg_angle_planner_node import LegAnglePlannerNode
from lls_control.nodes.node_main import run_nodes
from lls_control.nodes.swing_controller_node import SwingControllerNode


#: The four lls_control nodes, in the order they are built (also composed with the bridge: lls_sim graph).
CONTROLLER_NODES = (ContactDetector, LegAnglePlannerNode, CrankControllerNode, SwingControllerNode)


def main(args=None) -> int:
    return run_nodes(CONTROLLER_NODES, 'controllers', args)


if __name__ == '__main__':
    raise SystemExit(main())
