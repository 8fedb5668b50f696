"""``graph``: the bridge and the four lls_control nodes in one process.

``ros2 run lls_sim graph --ros-args --params-file bridge.yaml --params-file contact_detector.yaml ...``

The same five nodes as ``bridge``, ``contact_detector``, ``leg_angle_planner``,
``crank_controller`` and ``swing_controller`` (same names, topics, services
and parameters; node-specific settings in a parameters file keyed ``/**/bridge``:
a ``-p bridge:NAME:=VALUE`` rule cannot match a node in a namespace),
spun by one executor in one process, as a ROS 2 component container would.
All of them share the process's DDS participant, so the plan exchange
(/foot_contact out, the targets and the stance and swing plans back) is
delivered inside the process instead of through shared memory to four
other processes; every topic is still on DDS for ``ros2 topic echo``, the
supervisor and the recorder. ``run_stack.sh`` uses it in lockstep (its default
there; ``--one-process``); see
docs/node_graph.md for what it buys (benchmarks/bench_graph.py) and what it
costs (one crash takes all five nodes down; the bridge's zero-torque
shutdown still runs, and a hardware board's own watchdog disarms it).
"""
from lls_control.nodes.controllers_node import CONTROLLER_NODES
from lls_control.nodes.node_main import run_nodes
from lls_sim.bridge.backend import BackendError
from lls_sim.nodes.bridge import Bridge


def main(args=None) -> int:
    return run_nodes((Bridge, *CONTROLLER_NODES), 'graph', args, startup_errors=(BackendError,))


if __name__ == '__main__':
    raise SystemExit(main())
