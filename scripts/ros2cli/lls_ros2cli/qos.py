"""The ``--qos-*`` options of ros2topic and the QoS profile they describe."""

PROFILE_KEYS = ('system_default', 'sensor_data', 'services_default', 'parameters',
                'parameter_events', 'action_status_default', 'best_available')


def add_qos_arguments(parser, entity, default_profile):
    """Add --qos-profile/--qos-depth/--qos-history/--qos-reliability/--qos-durability."""
    parser.add_argument(
        '--qos-profile', choices=PROFILE_KEYS + ('default',), default=default_profile,
        help=f'Quality of service preset profile to {entity} with '
             '(default: %(default)s)')
    parser.add_argument(
        '--qos-depth', metavar='N', type=int, default=None,
        help='Queue size setting to subscribe with (overrides depth value of --qos-profile '
             'option)' if entity == 'subscribe' else
        'Queue size setting to publish with (overrides depth value of --qos-profile option)')
    parser.add_argument(
        '--qos-history', choices=('system_default', 'keep_last', 'keep_all'), default=None,
        help=f'History of samples setting to {entity} with (overrides history value of '
             '--qos-profile option, default: keep_last)')
    parser.add_argument(
        '--qos-reliability', choices=('system_default', 'reliable', 'best_effort'),
        default=None,
        help=f'Quality of service reliability setting to {entity} with (overrides '
             'reliability value of --qos-profile option)')
    parser.add_argument(
        '--qos-durability', choices=('system_default', 'transient_local', 'volatile'),
        default=None,
        help=f'Quality of service durability setting to {entity} with (overrides '
             'durability value of --qos-profile option)')


def explicit_qos_given(args):
    """True when any per-policy --qos-* option was given."""
    return any(getattr(args, key) is not None for key in
               ('qos_depth', 'qos_history', 'qos_reliability', 'qos_durability'))


def profile_from_args(args):
    """The QoSProfile: the preset, with each given --qos-* option applied."""
    from rclpy.qos import (QoSDurabilityPolicy, QoSHistoryPolicy, QoSPresetProfiles,
                           QoSProfile, QoSReliabilityPolicy)
    if args.qos_profile == 'default':  # rclpy's default: reliable, volatile, keep last 10
        profile = QoSProfile(depth=10)
    else:
        preset = QoSPresetProfiles.get_from_short_key(args.qos_profile)
        profile = QoSProfile(**{name: getattr(preset, name) for name in (
            'history', 'depth', 'reliability', 'durability')})
    if args.qos_reliability is not None:
        profile.reliability = QoSReliabilityPolicy.get_from_short_key(args.qos_reliability)
    if args.qos_durability is not None:
        profile.durability = QoSDurabilityPolicy.get_from_short_key(args.qos_durability)
    if args.qos_history is not None:
        profile.history = QoSHistoryPolicy.get_from_short_key(args.qos_history)
    if args.qos_depth is not None and args.qos_depth >= 0:
        profile.depth = args.qos_depth
    return profile


def subscription_profile(node, topic, args):
    """The profile echo/hz subscribe with: as requested, else matched to the publishers.

    As ros2topic: with no explicit policy, ask for RELIABLE (TRANSIENT_LOCAL)
    only when every publisher offers it, so the subscription matches them all.
    """
    from rclpy.qos import QoSDurabilityPolicy, QoSReliabilityPolicy
    profile = profile_from_args(args)
    if explicit_qos_given(args):
        return profile
    publishers = node.get_publishers_info_by_topic(topic)
    if not publishers:
        return profile
    qos_list = [info.qos_profile for info in publishers]
    all_reliable = all(q.reliability == QoSReliabilityPolicy.RELIABLE for q in qos_list)
    all_latched = all(q.durability == QoSDurabilityPolicy.TRANSIENT_LOCAL for q in qos_list)
    profile.reliability = (QoSReliabilityPolicy.RELIABLE if all_reliable
                           else QoSReliabilityPolicy.BEST_EFFORT)
    profile.durability = (QoSDurabilityPolicy.TRANSIENT_LOCAL if all_latched
                          else QoSDurabilityPolicy.VOLATILE)
    return profile
