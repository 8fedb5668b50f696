"""The graph's topics as Foxglove WebSocket channels (no rclpy here).

The ``foxglove_bridge`` node serves the graph with the WebSocket server of the
``foxglove-sdk`` pip package (the Foxglove app opens ``ws://HOST:8765``; the
sdk speaks the Foxglove WebSocket protocol, subprotocol ``foxglove.sdk.v1``).
Each topic with a publisher is one channel: schema ``pkg/msg/Type`` in
``ros2msg`` encoding (the full message definition, as an MCAP recording
carries it: :mod:`lls_sim.recording.msg_definitions`), messages in ``cdr``,
the bytes the graph published, untouched. This module decides:

* which channels to open and close as topics come and go
  (:func:`plan_channels`, once per discovery);
* which channels are wanted: :class:`Demand` counts the clients subscribed to
  each, so the node subscribes to a topic only while a client watches it;
* the channel and server objects of the sdk (:func:`open_channel`,
  :func:`start_server`); the sdk itself is imported only then, and its absence
  is a :class:`BridgeError` saying what to install.
"""
from __future__ import annotations

import threading
from dataclasses import dataclass
from pathlib import Path
from typing import Dict, FrozenSet, Iterable, Mapping, Optional, Sequence, Set, Tuple

from lls_sim.recording.msg_definitions import message_definition, normalise_type

SCHEMA_ENCODING = 'ros2msg'
MESSAGE_ENCODING = 'cdr'
SERVER_NAME = 'lls_sim foxglove_bridge'


class BridgeError(RuntimeError):
    """The bridge cannot start: the sdk is missing, or the address cannot be served."""


@dataclass(frozen=True)
class ChannelDescription:
    """One topic as a Foxglove channel: its schema (name and ros2msg text) and encodings."""

    topic: str
    schema_name: str          # 'pkg/msg/Type'
    schema: str               # the ros2msg definition text
    schema_encoding: str = SCHEMA_ENCODING
    message_encoding: str = MESSAGE_ENCODING


def describe_channel(topic: str, type_name: str,
                     prefixes: Optional[Iterable[Path]] = None) -> ChannelDescription:
    """The channel of ``topic`` (type 'pkg/msg/Type'); MessageDefinitionError if its .msg is not installed."""
    type_name = normalise_type(type_name)
    return ChannelDescription(topic, type_name, message_definition(type_name, prefixes))


@dataclass(frozen=True)
class ChannelPlan:
    """What one discovery changes: channels to open (topic, type) and to close (topic)."""

    open: Tuple[Tuple[str, str], ...]
    close: Tuple[str, ...]


def plan_channels(published: Mapping[str, Sequence[str]], served: Mapping[str, str],
                  refused: Iterable[Tuple[str, str]] = ()) -> ChannelPlan:
    """The channels to open and close so that every published topic is served once.

    ``published``: ``{topic: types}`` of the topics that have a publisher now;
    ``served``: ``{topic: type}`` of the open channels; ``refused``: the
    (topic, type) pairs that could not be described (not tried again). A topic
    is served with its first type, as the recorder records it. A channel
    closes when its topic has no publisher left or changed type (and then
    opens again with the new type).
    """
    refused = set(refused)
    close = tuple(sorted(topic for topic, type_name in served.items()
                         if not published.get(topic) or published[topic][0] != type_name))
    open_ = tuple(sorted((topic, types[0]) for topic, types in published.items()
                         if types and (topic not in served or topic in close)
                         and (topic, types[0]) not in refused))
    return ChannelPlan(open=open_, close=close)


@dataclass(frozen=True)
class DemandChange:
    """The channels with at least one subscribed client, and those a client joined since the last take."""

    wanted: FrozenSet[int]
    joined: FrozenSet[int]


class Demand:
    """Which clients are subscribed to which channels (by the sdk's ids).

    The sdk's server calls :meth:`subscribe` / :meth:`unsubscribe` from its own
    thread (an unsubscribe, a disconnect and a closed channel all end in
    ``on_unsubscribe``); the node's executor polls :meth:`take`. Thread-safe.
    """

    def __init__(self):
        self._lock = threading.Lock()
        self._clients: Dict[int, Set[int]] = {}
        self._joined: Set[int] = set()
        self._changed = False

    def subscribe(self, client_id: int, channel_id: int) -> None:
        with self._lock:
            self._clients.setdefault(channel_id, set()).add(client_id)
            self._joined.add(channel_id)
            self._changed = True

    def unsubscribe(self, client_id: int, channel_id: int) -> None:
        with self._lock:
            clients = self._clients.get(channel_id)
            if not clients or client_id not in clients:
                return
            clients.discard(client_id)
            if not clients:
                del self._clients[channel_id]
            self._changed = True

    def forget(self, channel_id: int) -> None:
        """A channel the node closed: no client can want it any more."""
        with self._lock:
            self._clients.pop(channel_id, None)
            self._joined.discard(channel_id)

    def take(self) -> Optional[DemandChange]:
        """The demand now, if it changed since the last take (else None)."""
        with self._lock:
            if not self._changed:
                return None
            change = DemandChange(frozenset(self._clients), frozenset(self._joined))
            self._joined.clear()
            self._changed = False
            return change


class DemandListener:
    """The sdk's ServerListener callbacks the bridge uses: subscriptions, counted in a :class:`Demand`."""

    def __init__(self, demand: Demand):
        self.demand = demand

    def on_subscribe(self, client, channel) -> None:
        self.demand.subscribe(client.id, channel.id)

    def on_unsubscribe(self, client, channel) -> None:
        self.demand.unsubscribe(client.id, channel.id)


def require_foxglove():
    """The sdk's module, or a BridgeError that says how to install it."""
    try:
        import foxglove
    except ImportError as err:
        if err.name != 'foxglove':
            raise
        raise BridgeError('the foxglove-sdk pip package is not installed: pip install -r '
                          'requirements-python.txt (it pins foxglove-sdk) in the python that '
                          'runs the nodes') from None
    return foxglove


def start_server(host: str, port: int, listener) -> tuple:
    """The sdk's WebSocket server on host:port (0: any free port) and its own context.

    Returns ``(server, context)``; channels opened in that context are
    advertised to its clients. A BridgeError when the address cannot be served.
    """
    foxglove = require_foxglove()
    context = foxglove.Context()
    try:
        server = foxglove.start_server(name=SERVER_NAME, host=host, port=port, context=context,
                                       server_listener=listener)
    except RuntimeError as err:
        reason = str(err).removeprefix('FoxgloveError: ')
        raise BridgeError(f'cannot serve ws://{host}:{port}: {reason}') from None
    return server, context


def open_channel(description: ChannelDescription, context):
    """The sdk's channel for ``description`` in ``context`` (advertised to every client at once)."""
    foxglove = require_foxglove()
    schema = foxglove.Schema(name=description.schema_name, encoding=description.schema_encoding,
                             data=description.schema.encode())
    return foxglove.Channel(description.topic, schema=schema,
                            message_encoding=description.message_encoding, context=context)
