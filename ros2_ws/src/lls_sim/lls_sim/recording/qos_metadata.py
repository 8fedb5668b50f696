"""Channel metadata as rosbag2's MCAP storage writes it.

rosbag2 (Jazzy, ``rosbag2_storage_mcap``) puts two keys on every channel:

* ``offered_qos_profiles``: the QoS profiles the topic's publishers offered,
  a YAML sequence as ``rosbag2_storage::serialize_rclcpp_qos_vector``
  writes it (metadata version 9: policies by name, durations as sec/nsec)::

      - history: keep_last
        depth: 10
        reliability: reliable
        durability: transient_local
        deadline:
          sec: 9223372036
          nsec: 854775807
        ...

  ``ros2 bag play`` offers these again; an infinite duration is
  ``RMW_DURATION_INFINITE`` (2^63 - 1 ns), as rmw reports it.
* ``topic_type_hash``: the type's RIHS01 hash (empty when unknown).
"""
from __future__ import annotations

from typing import Iterable, List, Mapping

import yaml

NS_PER_S = 1_000_000_000


def _policy_name(policy) -> str:
    """``ReliabilityPolicy.RELIABLE`` -> ``'reliable'`` (rmw_qos_*_policy_to_str); strings pass."""
    return policy if isinstance(policy, str) else policy.name.lower()


def _rmw_time(duration) -> dict:
    nanoseconds = duration if isinstance(duration, int) else duration.nanoseconds
    return {'sec': nanoseconds // NS_PER_S, 'nsec': nanoseconds % NS_PER_S}


def qos_profile_entry(profile) -> dict:
    """One profile (an rclpy QoSProfile) as rosbag2's YAML mapping, in its key order."""
    return {
        'history': _policy_name(profile.history),
        'depth': int(profile.depth),
        'reliability': _policy_name(profile.reliability),
        'durability': _policy_name(profile.durability),
        'deadline': _rmw_time(profile.deadline),
        'lifespan': _rmw_time(profile.lifespan),
        'liveliness': _policy_name(profile.liveliness),
        'liveliness_lease_duration': _rmw_time(profile.liveliness_lease_duration),
        'avoid_ros_namespace_conventions': bool(profile.avoid_ros_namespace_conventions),
    }


def offered_qos_profiles_yaml(profiles: Iterable) -> str:
    """The ``offered_qos_profiles`` text for these profiles ('' for none, as rosbag2)."""
    entries: List[dict] = [qos_profile_entry(p) for p in profiles]
    if not entries:
        return ''
    return yaml.safe_dump(entries, sort_keys=False, default_flow_style=False)


def channel_metadata(endpoints: Iterable) -> Mapping[str, str]:
    """``offered_qos_profiles`` and ``topic_type_hash`` from rclpy TopicEndpointInfos."""
    endpoints = list(endpoints)
    type_hash = str(getattr(endpoints[0], 'topic_type_hash', '')) if endpoints else ''
    return {
        'offered_qos_profiles': offered_qos_profiles_yaml(e.qos_profile for e in endpoints),
        'topic_type_hash': '' if type_hash == 'INVALID' else type_hash,
    }


def discovered_profile(reliability: str, durability: str):
    """A profile as discovery reports a remote publisher's: history unknown (depth 0),
    infinite durations, automatic liveliness, and the given reliability and durability."""
    from types import SimpleNamespace
    infinite = 2 ** 63 - 1
    return SimpleNamespace(
        history='unknown', depth=0, reliability=reliability, durability=durability,
        deadline=infinite, lifespan=infinite, liveliness='automatic',
        liveliness_lease_duration=infinite, avoid_ros_namespace_conventions=False)
