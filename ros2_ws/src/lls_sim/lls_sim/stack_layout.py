"""The node graph that ``scripts/run_stack.sh`` starts, as data: one list for the launch file and its test.

Each :class:`GraphNode` is started with ``ros2 run <package> <executable>``
under its ``name``, with ``<package>/config/<name>.yaml`` and its profiles
(the planner's expert tuning, ``config/gait_tuning.yaml``); the launch file
(``launch/lls_stack.launch.py``) starts exactly these, and
tests/test_launch_file.py checks the list against the orchestrator's
``start_node`` lines, so the two cannot drift apart.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Tuple


@dataclass(frozen=True)
class GraphNode:
    """One node of the graph: its name, package and executable (``ros2 run PACKAGE EXECUTABLE``)."""

    name: str
    package: str
    executable: str
    profiles: Tuple[str, ...] = ()

    @property
    def configs(self) -> Tuple[str, ...]:
        """Its parameter files, relative to the package's share directory: its own, then its profiles."""
        return tuple(f'config/{stem}.yaml' for stem in (self.name, *self.profiles))


#: The graph's nodes in run_stack.sh's start order, one process each (its --separate layout, the default in
#: real time; in lockstep the first five share one process), the supervisor last.
GRAPH_NODES: Tuple[GraphNode, ...] = (
    GraphNode('bridge', 'lls_sim', 'bridge'),
    GraphNode('contact_detector', 'lls_control', 'contact_detector'),
    GraphNode('leg_angle_planner', 'lls_control', 'leg_angle_planner', profiles=('gait_tuning',)),
    GraphNode('crank_controller', 'lls_control', 'crank_controller'),
    GraphNode('swing_controller', 'lls_control', 'swing_controller'),
    GraphNode('leg_odometry', 'lls_control', 'leg_odometry'),
    GraphNode('robot_state', 'lls_sim', 'robot_state'),
    GraphNode('supervisor', 'lls_sim', 'supervisor'),
)

#: The launch arguments, their defaults and meaning (run_stack.sh's options of the same names).
LAUNCH_ARGUMENTS = {
    'speed': ('1.0', 'commanded forward speed [m/s]'),
    'duration': ('20.0', 'robot time to run after arming [s]'),
    'mode': ('lockstep', 'lockstep (deterministic) or realtime'),
    'namespace': ('', 'run the whole graph under /NAMESPACE (its topics, services and /clock)'),
}


def node_overrides(name: str, speed: float, duration: float, mode: str) -> dict:
    """The parameters run_stack.sh sets on node ``name`` on top of its YAML file (the MuJoCo robot)."""
    if mode not in ('lockstep', 'realtime'):
        raise ValueError(f"mode must be 'lockstep' or 'realtime', got {mode!r}")
    out = {'use_sim_time': True}
    if name == 'bridge':
        out.update(backend='mujoco', stepping=mode, start_speed=speed)
    elif name == 'leg_angle_planner':
        out.update(speed=speed)
    elif name == 'supervisor':
        out.update(duration=duration, cmd_speed=speed)
    return out


def clock_topic(namespace: str) -> str:
    """/clock, or /NS/clock under a namespace (the one absolute name, remapped as run_stack.sh does)."""
    ns = namespace.strip('/')
    return f'/{ns}/clock' if ns else '/clock'
