"""Write already-serialised ROS 2 messages (CDR) to an MCAP file.

The recorder node subscribes with ``raw=True`` and hands the CDR bytes here
untouched, as rosbag2 does: no decode/encode on the hot path. Each topic gets
a ``ros2msg`` schema (:mod:`.msg_definitions`) so Foxglove and
``mcap_ros2.reader`` can decode it. At close it writes rosbag2's metadata
record (:mod:`.bag_metadata`); :func:`recording_path` makes a bag folder of a
``--record`` path that is not a ``.mcap`` file, with its ``metadata.yaml``.
"""
from __future__ import annotations

import os
from typing import Dict, Mapping, Optional

from mcap.well_known import MessageEncoding, SchemaEncoding
from mcap.writer import CompressionType, Writer

from lls_sim.recording.bag_metadata import RECORD_KEY, RECORD_NAME, BagStats, bag_metadata, metadata_yaml
from lls_sim.recording.msg_definitions import message_definition


class RecordingError(OSError):
    """The recording file cannot be written (one line: the path and the reason)."""


def open_for_writing(path: str):
    """``open(path, 'wb')`` (its missing folders made first, as rosbag2 does), or a
    RecordingError naming the path and the reason."""
    try:
        parent = os.path.dirname(path)
        if parent and not os.path.exists(parent):
            os.makedirs(parent)
        return open(path, 'wb')
    except OSError as err:
        reason = err.strerror or str(err)
        raise RecordingError(f"cannot write the recording '{path}': {reason}") from None


def recording_path(output: str) -> tuple:
    """(the MCAP file, the bag folder or None) of an ``output`` path: a ``.mcap`` file is written as
    it is; anything else is a bag folder NAME holding NAME_0.mcap and metadata.yaml, as ros2 bag
    record -s mcap makes one."""
    if output.endswith('.mcap'):
        return output, None
    folder = output.rstrip('/') or output
    return os.path.join(folder, f'{os.path.basename(folder)}_0.mcap'), folder


class McapRecorder:
    """An open MCAP file that topics are added to and CDR messages written into."""

    def __init__(self, path: str, compression: CompressionType = CompressionType.ZSTD,
                 bag_folder: Optional[str] = None):
        self.path = path
        self.bag_folder = bag_folder
        self.stats = BagStats()
        if bag_folder is not None and os.path.exists(bag_folder):
            raise RecordingError(f"cannot write the recording '{bag_folder}': the bag folder exists "
                                 '(rosbag2 does not overwrite one)')
        self._stream = open_for_writing(path)
        self._writer = Writer(self._stream, compression=compression)
        self._writer.start(profile='ros2', library='lls_sim recorder')
        self._channels: Dict[str, int] = {}
        self._schemas: Dict[str, int] = {}
        self._sequence: Dict[str, int] = {}
        self.messages_written = 0

    def has_topic(self, topic: str) -> bool:
        return topic in self._channels

    def add_topic(self, topic: str, type_name: str, definition: Optional[str] = None,
                  metadata: Optional[Mapping[str, str]] = None) -> None:
        """Register topic with its type ('pkg/msg/Type'); definition read from share/ if None.

        ``metadata``: the channel's metadata (rosbag2 writes ``offered_qos_profiles``
        and ``topic_type_hash``, :mod:`.qos_metadata`).
        """
        if topic in self._channels:
            return
        if type_name not in self._schemas:
            text = message_definition(type_name) if definition is None else definition
            self._schemas[type_name] = self._writer.register_schema(
                name=type_name, encoding=SchemaEncoding.ROS2, data=text.encode())
        self._channels[topic] = self._writer.register_channel(
            topic=topic, message_encoding=MessageEncoding.CDR,
            schema_id=self._schemas[type_name], metadata=dict(metadata or {}))
        self._sequence[topic] = 0
        self.stats.add_topic(topic, type_name, dict(metadata or {}))

    def write(self, topic: str, cdr: bytes, log_time_ns: int, publish_time_ns: Optional[int] = None) -> None:
        """Append one serialised message of a registered topic."""
        seq = self._sequence[topic]
        self._sequence[topic] = seq + 1
        self._writer.add_message(
            channel_id=self._channels[topic], log_time=log_time_ns, data=bytes(cdr),
            publish_time=log_time_ns if publish_time_ns is None else publish_time_ns,
            sequence=seq)
        self.messages_written += 1
        self.stats.count(topic, log_time_ns)

    def close(self) -> None:
        """rosbag2's metadata record, the summary section, close; then a bag folder's metadata.yaml
        (idempotent)."""
        if self._stream.closed:
            return
        metadata = bag_metadata(self.stats, os.path.basename(self.path))
        self._writer.add_metadata(RECORD_NAME, {RECORD_KEY: metadata_yaml(metadata)})
        self._writer.finish()
        self._stream.close()
        if self.bag_folder is not None:
            with open(os.path.join(self.bag_folder, 'metadata.yaml'), 'w') as fh:
                fh.write(metadata_yaml(metadata, wrapped=True))
