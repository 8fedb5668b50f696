"""``recorder`` node: record every topic of the graph to an MCAP file.

``ros2 run lls_sim recorder --ros-args -p output:=run.mcap``

Discovers topics once a second and subscribes to each new one with
``raw=True``, writing the CDR bytes untouched (lls_sim.recording). The file
opens in Foxglove; ``ros2 run lls_sim plot_recording run.mcap`` plots it.

What makes it read well there:

* **rosbag2's times.** The log time is the reception time: the node's
  clock when the message is taken (with ``use_sim_time`` the robot's time,
  which moves with ``/clock``, as rosbag2's recorder takes it then); the
  publish time is the message's source stamp, its ``header.stamp`` (a
  ``builtin_interfaces/Time`` first, as ``/clock``), read from the CDR
  without decoding (:mod:`lls_sim.recording.cdr`), else the reception time.
  Foxglove plots a topic by its stamp with ``.header.stamp`` as the x axis.
* **rosbag2's metadata record** (``rosbag2`` / ``serialized_metadata``,
  version 9) at close; an ``output`` that is not a ``.mcap`` file is a bag
  folder with ``<name>_0.mcap`` and ``metadata.yaml``
  (:mod:`lls_sim.recording.bag_metadata`).
* **/tf**: the graph's own, as any topic (run_stack.sh's robot_state node:
  odom -> base_link and the legs' frames, with ``/robot_description``).
  A graph without one gets a /tf channel odom -> base_link derived from the
  odometry (``/ground_truth/odom`` in the simulation, else ``/odom``;
  :mod:`lls_sim.recording.tf`), until the graph's own appears.
* **rosbag2's channel metadata**: ``offered_qos_profiles`` (the publishers'
  QoS, YAML) and ``topic_type_hash`` (:mod:`lls_sim.recording.qos_metadata`).

Subscriptions ask for what every publisher offers, as rosbag2 does:
reliable (transient local) only when all publishers offer it, with a deep
queue so bursts are not lost. An output file that cannot be written stops
the node at start with one line (``recorder: cannot write the recording
'...': Permission denied``) and exit status 1.
"""
from __future__ import annotations

from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from rclpy.qos import QoSProfile
from rclpy.serialization import deserialize_message

from lls_control.nodes.node_main import run_node
from lls_control.nodes.parameters import ParamSpec, declare_parameters
from lls_sim.nodes.topic_discovery import adapted_qos, message_class
from lls_sim.recording.cdr import has_leading_stamp, leading_stamp_ns
from lls_sim.recording.mcap_recorder import McapRecorder, RecordingError, recording_path
from lls_sim.recording.msg_definitions import MessageDefinitionError
from lls_sim.recording.qos_metadata import (channel_metadata, discovered_profile,
                                            offered_qos_profiles_yaml)
from lls_sim.recording.tf import (ODOMETRY_SOURCES, ODOMETRY_TYPE, TF_DURABILITY,
                                  TF_RELIABILITY, TF_TOPIC, TF_TYPE, tf_cdr_from_odometry,
                                  tf_message_definition)

PARAMETERS = (
    ParamSpec('output', 'recording.mcap', 'MCAP file to write (overwritten), or a bag folder (a path not '
              'ending in .mcap: <name>_0.mcap and metadata.yaml in it)'),
    ParamSpec('discovery_period', 1.0, 'seconds between topic discoveries', 0.05, 60.0),
    ParamSpec('queue_depth', 2000, 'subscription queue depth per topic', 1, 100000),
)


class Recorder(Node):
    """Subscribes to every topic it discovers and writes them to MCAP."""

    def __init__(self):
        super().__init__('recorder')
        self.p = declare_parameters(self, PARAMETERS)
        path, folder = recording_path(self.p['output'])
        self.mcap = McapRecorder(path, bag_folder=folder)
        self.subs = {}
        self.skipped = set()
        self.stamped = set()          # topics whose publish time is their header.stamp
        self.tf_source = None         # the odometry topic /tf is derived from
        self.odometry_class = None
        # Discovery paces itself on wall time: in lockstep, sim time may stall.
        self.create_timer(self.p['discovery_period'], self.discover,
                          clock=Clock(clock_type=ClockType.STEADY_TIME))
        self.discover()
        self.get_logger().info(f"recording every topic to {self.p['output']}")

    def qos_for(self, topic: str) -> QoSProfile:
        """rosbag2's adapt_request_to_offers: what every publisher of topic can serve."""
        return adapted_qos((i.qos_profile for i in self.get_publishers_info_by_topic(topic)),
                           self.p['queue_depth'])

    def discover(self) -> None:
        # The graph's own /tf first: if there is one, it is recorded and none is derived.
        for topic, types in sorted(self.get_topic_names_and_types(),
                                   key=lambda entry: entry[0] != TF_TOPIC):
            if topic in self.subs or topic in self.skipped or not types:
                continue
            publishers = self.get_publishers_info_by_topic(topic)
            if not publishers:
                continue
            if topic == TF_TOPIC and self.tf_source is not None:
                # The graph's own /tf wins whenever it appears: derived until now, recorded from now on.
                self.get_logger().info(f"recording the graph's {TF_TOPIC} from now on ({TF_TOPIC} was "
                                       f'derived from {self.tf_source} until now)')
                self.tf_source = None
            try:
                msg_class = message_class(types[0])
                self.mcap.add_topic(topic, types[0], metadata=channel_metadata(publishers))
            except (MessageDefinitionError, ImportError, AttributeError) as err:
                self.get_logger().warning(f'not recording {topic}: {err}')
                self.skipped.add(topic)
                continue
            if has_leading_stamp(msg_class):
                self.stamped.add(topic)
            if topic in ODOMETRY_SOURCES and types[0] == ODOMETRY_TYPE:
                self.consider_tf_source(topic, msg_class)
            self.subs[topic] = self.create_subscription(
                msg_class, topic, lambda cdr, t=topic: self.on_message(t, cdr),
                self.qos_for(topic), raw=True)

    def consider_tf_source(self, topic: str, odometry_class) -> None:
        """Derive /tf from ``topic`` (the preferred odometry source seen so far)."""
        if TF_TOPIC in self.subs:
            return        # the graph publishes its own /tf: recorded as it is
        if self.tf_source is not None and (
                ODOMETRY_SOURCES.index(self.tf_source) <= ODOMETRY_SOURCES.index(topic)):
            return
        if not self.mcap.has_topic(TF_TOPIC):
            self.mcap.add_topic(TF_TOPIC, TF_TYPE, definition=tf_message_definition(),
                                metadata={'offered_qos_profiles': offered_qos_profiles_yaml(
                                    [discovered_profile(TF_RELIABILITY, TF_DURABILITY)]),
                                          'topic_type_hash': ''})
        self.tf_source, self.odometry_class = topic, odometry_class
        self.get_logger().info(f'{TF_TOPIC} (odom -> base_link) derived from {topic}')

    def on_message(self, topic: str, cdr: bytes) -> None:
        """One message as rosbag2 records it: logged when received, published at its source stamp."""
        received = self.get_clock().now().nanoseconds
        stamp = leading_stamp_ns(cdr) if topic in self.stamped else None
        sent = received if stamp is None else stamp
        self.mcap.write(topic, cdr, received, publish_time_ns=sent)
        if topic == self.tf_source:
            odom = deserialize_message(cdr, self.odometry_class)
            self.mcap.write(TF_TOPIC, tf_cdr_from_odometry(odom), received, publish_time_ns=sent)

    def on_shutdown(self) -> None:
        self.mcap.close()
        self.get_logger().info(
            f"wrote {self.mcap.messages_written} messages on {len(self.subs)} topics "
            f"to {self.p['output']}")


def main(args=None) -> int:
    return run_node(Recorder, 'recorder', args, startup_errors=(RecordingError,))


if __name__ == '__main__':
    raise SystemExit(main())
