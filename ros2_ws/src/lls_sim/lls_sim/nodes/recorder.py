"""``recorder`` node: record every topic of the graph to an MCAP file.

``ros2 run lls_sim recorder --ros-args -p output:=run.mcap``

Discovers topics once a second and subscribes to each new one with
``raw=True``, writing the CDR bytes untouched (lls_sim.recording). The file
opens in Foxglove; ``ros2 run lls_sim plot_recording run.mcap`` plots it.
Subscriptions match the publishers' reliability (best effort where any
publisher is best effort), with a deep queue so bursts are not lost.
"""
from __future__ import annotations

from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from rclpy.qos import QoSProfile, ReliabilityPolicy

from lls_control.nodes.node_main import run_node
from lls_control.nodes.parameters import ParamSpec, declare_parameters
from lls_sim.recording.mcap_recorder import McapRecorder
from lls_sim.recording.msg_definitions import MessageDefinitionError

PARAMETERS = (
    ParamSpec('output', 'recording.mcap', 'MCAP file to write (overwritten)'),
    ParamSpec('discovery_period', 1.0, 'seconds between topic discoveries', 0.05, 60.0),
    ParamSpec('queue_depth', 2000, 'subscription queue depth per topic', 1, 100000),
)


class Recorder(Node):
    """Subscribes to every topic it discovers and writes them to MCAP."""

    def __init__(self):
        super().__init__('recorder')
        self.p = declare_parameters(self, PARAMETERS)
        self.mcap = McapRecorder(self.p['output'])
        self.subs = {}
        self.skipped = set()
        # Discovery paces itself on wall time: in lockstep, sim time may stall.
        self.create_timer(self.p['discovery_period'], self.discover,
                          clock=Clock(clock_type=ClockType.STEADY_TIME))
        self.discover()
        self.get_logger().info(f"recording every topic to {self.p['output']}")

    def qos_for(self, topic: str) -> QoSProfile:
        infos = self.get_publishers_info_by_topic(topic)
        best_effort = any(i.qos_profile.reliability == ReliabilityPolicy.BEST_EFFORT for i in infos)
        return QoSProfile(depth=self.p['queue_depth'],
                          reliability=ReliabilityPolicy.BEST_EFFORT if best_effort
                          else ReliabilityPolicy.RELIABLE)

    def discover(self) -> None:
        for topic, types in self.get_topic_names_and_types():
            if topic in self.subs or topic in self.skipped or not types:
                continue
            if not self.get_publishers_info_by_topic(topic):
                continue
            try:
                self.mcap.add_topic(topic, types[0])
                msg_class = _import_message(types[0])
            except (MessageDefinitionError, ImportError, AttributeError) as err:
                self.get_logger().warning(f'not recording {topic}: {err}')
                self.skipped.add(topic)
                continue
            self.subs[topic] = self.create_subscription(
                msg_class, topic, lambda cdr, t=topic: self.on_message(t, cdr),
                self.qos_for(topic), raw=True)

    def on_message(self, topic: str, cdr: bytes) -> None:
        self.mcap.write(topic, cdr, self.get_clock().now().nanoseconds)

    def on_shutdown(self) -> None:
        self.mcap.close()
        self.get_logger().info(
            f"wrote {self.mcap.messages_written} messages on {len(self.subs)} topics "
            f"to {self.p['output']}")


def _import_message(type_name: str):
    """The Python class of 'pkg/msg/Type'."""
    import importlib
    pkg, kind, name = type_name.split('/')
    return getattr(importlib.import_module(f'{pkg}.{kind}'), name)


def main(args=None) -> int:
    return run_node(Recorder, 'recorder', args)


if __name__ == '__main__':
    raise SystemExit(main())
