"""``foxglove_bridge`` node: the graph's topics live in the Foxglove app, no ROS on the viewer's side.

``ros2 run lls_sim foxglove_bridge`` (``--ros-args -p host:=0.0.0.0`` to serve
the LAN), then in the Foxglove app: Open connection, Foxglove WebSocket,
``ws://HOST:8765``.

A WebSocket server of the ``foxglove-sdk`` pip package
(:mod:`lls_sim.live_view.foxglove_channels`): every topic with a publisher
is advertised as a channel (``ros2msg`` schema, ``cdr`` messages), found by a
discovery once a second as the recorder's; a topic whose publishers are gone
is unadvertised. The node subscribes to a topic (``raw=True``, with a QoS
every publisher can serve, as the recorder) only while a client is subscribed
to its channel, and forwards the CDR bytes untouched, logged at their
reception time (the node's clock). A latched (transient local) topic's last
messages go again to the channel when another client subscribes to it, so a
second viewer also gets ``/robot_description``.

The server parses what clients send; a malformed message gets an error
status back and changes nothing, so one bad client never stops the others.
A port already in use stops the node at start with one line and exit status 1.
"""
from __future__ import annotations

from collections import deque
from dataclasses import dataclass, field

from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy

from lls_control.nodes.node_main import run_node
from lls_control.nodes.parameters import ParamSpec, declare_parameters
from lls_sim.live_view.foxglove_channels import (BridgeError, Demand, DemandListener,
                                                 describe_channel, open_channel, plan_channels,
                                                 start_server)
from lls_sim.nodes.topic_discovery import adapted_qos, message_class
from lls_sim.recording.msg_definitions import MessageDefinitionError

PARAMETERS = (
    ParamSpec('port', 8765, 'TCP port of the WebSocket server (the Foxglove app opens '
              'ws://HOST:PORT); 0: any free port, named in the log', 0, 65535),
    ParamSpec('host', '127.0.0.1', 'address the WebSocket server listens on: 127.0.0.1 serves '
              'this machine only (as DDS stays on loopback), 0.0.0.0 serves the LAN'),
    ParamSpec('discovery_period', 1.0, 'seconds between topic discoveries', 0.05, 60.0),
)

QUEUE_DEPTH = 100          # per subscription; the server keeps its own backlog per client
LATCHED_KEPT = 10          # last messages of a transient-local topic, sent again to a new viewer
DEMAND_PERIOD_S = 0.1      # how often the clients' subscriptions are followed


@dataclass
class Served:
    """One open channel and, while a client watches it, its subscription."""

    type_name: str
    msg_class: type
    channel: object
    subscription: object = None
    latched: deque = field(default_factory=lambda: deque(maxlen=LATCHED_KEPT))
    is_latched: bool = False


class FoxgloveBridge(Node):
    """Advertises every published topic to Foxglove clients and forwards the watched ones."""

    def __init__(self):
        super().__init__('foxglove_bridge')
        self.p = declare_parameters(self, PARAMETERS)
        self.demand = Demand()
        self.server, self.sdk_context = start_server(self.p['host'], self.p['port'],
                                                     DemandListener(self.demand))
        self.served = {}          # topic -> Served
        self.refused = set()      # (topic, type) without a message definition or class
        steady = Clock(clock_type=ClockType.STEADY_TIME)   # lockstep sim time may stall
        self.create_timer(self.p['discovery_period'], self.discover, clock=steady)
        self.create_timer(DEMAND_PERIOD_S, self.follow_demand, clock=steady)
        self.discover()
        self.get_logger().info(
            f"serving the graph to Foxglove on ws://{self.p['host']}:{self.server.port}")

    def discover(self) -> None:
        published = {topic: types for topic, types in self.get_topic_names_and_types()
                     if types and self.count_publishers(topic)}
        plan = plan_channels(published, {t: s.type_name for t, s in self.served.items()},
                             self.refused)
        for topic in plan.close:
            self.close(topic)
        for topic, type_name in plan.open:
            try:
                msg_class = message_class(type_name)
                description = describe_channel(topic, type_name)
            except (MessageDefinitionError, ImportError, AttributeError, ValueError) as err:
                self.get_logger().warning(f'not serving {topic}: {err}')
                self.refused.add((topic, type_name))
                continue
            self.served[topic] = Served(type_name, msg_class, open_channel(description, self.sdk_context))

    def close(self, topic: str) -> None:
        served = self.served.pop(topic)
        if served.subscription is not None:
            self.destroy_subscription(served.subscription)
        self.demand.forget(served.channel.id())
        served.channel.close()

    def follow_demand(self) -> None:
        """Subscribe to the topics clients watch, unsubscribe from the others; replay latched ones."""
        change = self.demand.take()
        if change is None:
            return
        for topic, served in self.served.items():
            channel_id = served.channel.id()
            if channel_id not in change.wanted:
                if served.subscription is not None:
                    self.destroy_subscription(served.subscription)
                    served.subscription = None
                    served.latched.clear()
            elif served.subscription is None:
                qos = adapted_qos((i.qos_profile for i in self.get_publishers_info_by_topic(topic)),
                                  QUEUE_DEPTH)
                served.is_latched = qos.durability == DurabilityPolicy.TRANSIENT_LOCAL
                served.subscription = self.create_subscription(
                    served.msg_class, topic, lambda cdr, s=served: self.forward(s, cdr), qos, raw=True)
            elif channel_id in change.joined:
                # Already subscribed: the new viewer gets the latched messages from here.
                for cdr in served.latched:
                    served.channel.log(cdr, log_time=self.get_clock().now().nanoseconds)

    def forward(self, served: Served, cdr: bytes) -> None:
        if served.is_latched:
            served.latched.append(cdr)
        served.channel.log(cdr, log_time=self.get_clock().now().nanoseconds)

    def on_shutdown(self) -> None:
        self.server.stop()
        for topic in list(self.served):
            self.close(topic)


def main(args=None) -> int:
    return run_node(FoxgloveBridge, 'foxglove_bridge', args, startup_errors=(BridgeError,))


if __name__ == '__main__':
    raise SystemExit(main())
