"""rosbag2's bag metadata (version 9, Jazzy) for an MCAP recording: the ``rosbag2`` record and metadata.yaml.

rosbag2's MCAP storage (rosbag2_storage_mcap, mcap_storage.cpp ``update_metadata``) writes an MCAP
Metadata record named ``rosbag2`` whose key ``serialized_metadata`` holds the YAML of its
BagMetadata (rosbag2_storage/yaml.hpp), and the bag folder's ``metadata.yaml`` holds the same under
the key ``rosbag2_bagfile_information`` (rosbag2_storage/metadata_io.cpp). The fields, in its order:
version, storage_identifier, duration, starting_time, message_count, topics_with_message_count
(each topic's name, type, serialization_format, offered_qos_profiles as a sequence,
type_description_hash, and its count), compression_format, compression_mode, relative_file_paths,
files, custom_data, ros_distro. Times are the messages' log times (rosbag2's reception times).
"""
from __future__ import annotations

import os
from dataclasses import dataclass, field
from typing import Dict, List, Optional

import yaml

#: rosbag2_storage::BagMetadata::version in Jazzy.
METADATA_VERSION = 9
RECORD_NAME = 'rosbag2'
RECORD_KEY = 'serialized_metadata'
FILE_KEY = 'rosbag2_bagfile_information'


@dataclass
class TopicStats:
    """What the metadata says of one topic: its type, its channel's QoS YAML and hash, its messages."""

    type_name: str
    offered_qos_profiles: str = ''
    type_description_hash: str = ''
    message_count: int = 0


@dataclass
class BagStats:
    """Counts and the log-time span of a recording, kept as it is written."""

    topics: Dict[str, TopicStats] = field(default_factory=dict)
    first_ns: Optional[int] = None
    last_ns: Optional[int] = None

    def add_topic(self, topic: str, type_name: str, metadata: Dict[str, str]) -> None:
        self.topics.setdefault(topic, TopicStats(type_name, metadata.get('offered_qos_profiles', ''),
                                                 metadata.get('topic_type_hash', '')))

    def count(self, topic: str, log_time_ns: int) -> None:
        self.topics[topic].message_count += 1
        self.first_ns = log_time_ns if self.first_ns is None else min(self.first_ns, log_time_ns)
        self.last_ns = log_time_ns if self.last_ns is None else max(self.last_ns, log_time_ns)

    @property
    def message_count(self) -> int:
        return sum(t.message_count for t in self.topics.values())


def bag_metadata(stats: BagStats, file_name: str, ros_distro: Optional[str] = None) -> dict:
    """The BagMetadata of one MCAP file, as rosbag2 encodes it (a mapping in its field order)."""
    start = stats.first_ns if stats.first_ns is not None else 0
    duration = (stats.last_ns - stats.first_ns) if stats.first_ns is not None else 0
    topics = [{'topic_metadata': {'name': name, 'type': t.type_name, 'serialization_format': 'cdr',
                                  'offered_qos_profiles': yaml.safe_load(t.offered_qos_profiles) or [],
                                  'type_description_hash': t.type_description_hash},
               'message_count': t.message_count}
              for name, t in stats.topics.items()]
    return {
        'version': METADATA_VERSION,
        'storage_identifier': 'mcap',
        'duration': {'nanoseconds': duration},
        'starting_time': {'nanoseconds_since_epoch': start},
        'message_count': stats.message_count,
        'topics_with_message_count': topics,
        'compression_format': '',
        'compression_mode': '',
        'relative_file_paths': [file_name],
        'files': [{'path': file_name, 'starting_time': {'nanoseconds_since_epoch': start},
                   'duration': {'nanoseconds': duration}, 'message_count': stats.message_count}],
        'custom_data': None,
        'ros_distro': ros_distro or os.environ.get('ROS_DISTRO') or 'jazzy',
    }


def metadata_yaml(metadata: dict, wrapped: bool = False) -> str:
    """YAML of the metadata: the record's value, or (``wrapped``) the bag folder's metadata.yaml."""
    return yaml.safe_dump({FILE_KEY: metadata} if wrapped else metadata, sort_keys=False,
                          default_flow_style=False)
