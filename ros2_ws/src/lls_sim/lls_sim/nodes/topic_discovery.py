"""The rclpy side shared by the nodes that follow every topic of the graph.

The ``recorder`` (to MCAP) and the ``foxglove_bridge`` (to the Foxglove app)
discover topics by name and type, subscribe with ``raw=True`` and pass the CDR
bytes on untouched. Both need the message class of a discovered type name and
a subscription QoS every publisher of the topic can serve.
"""
from __future__ import annotations

import importlib
from typing import Iterable

from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy


def message_class(type_name: str):
    """The Python class of 'pkg/msg/Type' (ImportError, AttributeError or ValueError if there is none)."""
    pkg, kind, name = type_name.split('/')
    return getattr(importlib.import_module(f'{pkg}.{kind}'), name)


def adapted_qos(offered: Iterable[QoSProfile], depth: int) -> QoSProfile:
    """rosbag2's adapt_request_to_offers: what every one of the ``offered`` profiles can serve.

    Reliable only when all publishers are reliable, transient local only when
    all are; a keep-last queue of ``depth``.
    """
    offered = list(offered)
    reliable = all(p.reliability == ReliabilityPolicy.RELIABLE for p in offered)
    latched = all(p.durability == DurabilityPolicy.TRANSIENT_LOCAL for p in offered)
    return QoSProfile(
        depth=depth,
        reliability=ReliabilityPolicy.RELIABLE if reliable else ReliabilityPolicy.BEST_EFFORT,
        durability=DurabilityPolicy.TRANSIENT_LOCAL if latched else DurabilityPolicy.VOLATILE)
