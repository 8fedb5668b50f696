"""Argument parsing and dispatch of ``ros2 <verb> ...``.

Mirrors ros2cli's conventions: a verb's ``main(args)`` returns an exit code
(int or None) or an error message (str), printed on stderr with exit code 1;
a ``RuntimeError`` is reported the same way; Ctrl-C exits with code 2
(``signal.SIGINT``), as ros2cli does.
"""
import argparse
import importlib
import os
import signal
import sys

# (verb name, module implementing it, one-line help)
VERBS = (
    ('interface', 'lls_ros2cli.interface', 'Show information about ROS interfaces'),
    ('lifecycle', 'lls_ros2cli.lifecycle', 'Various lifecycle related sub-commands'),
    ('node', 'lls_ros2cli.node', 'Various node related sub-commands'),
    ('param', 'lls_ros2cli.param', 'Various param related sub-commands'),
    ('run', 'lls_ros2cli.run', 'Run a package specific executable'),
    ('service', 'lls_ros2cli.service', 'Various service related sub-commands'),
    ('topic', 'lls_ros2cli.topic', 'Various topic related sub-commands'),
)

DESCRIPTION = (
    'ros2 is an extensible command-line tool for ROS 2. '
    '(This is the project\'s fallback implementation, used because the real '
    'ros2cli is not installed; see docs/ros2_cli.md.)')


def build_parser(verb=None):
    """Return the top-level parser; only ``verb``'s module is imported, if given."""
    parser = argparse.ArgumentParser(
        prog='ros2', description=DESCRIPTION,
        formatter_class=argparse.RawDescriptionHelpFormatter)
    subparsers = parser.add_subparsers(
        dest='verb', metavar='Call `ros2 <command> -h` for more detailed usage.',
        title='Commands')
    subparsers.required = True
    for name, module_name, help_text in VERBS:
        verb_parser = subparsers.add_parser(name, help=help_text, description=help_text)
        if verb is None or name == verb:
            module = importlib.import_module(module_name)
            module.add_arguments(verb_parser)
            verb_parser.set_defaults(_main=module.main, _parser=verb_parser)
    return parser


def _requested_verb(argv):
    """The verb named first in argv, if it is one of ours (to import only its module)."""
    for arg in argv:
        if arg.startswith('-'):
            return None
        return arg if arg in {name for name, _, _ in VERBS} else None
    return None


def run_verb(args):
    """Call the chosen verb and turn its outcome into an exit code."""
    try:
        result = args._main(args)
    except KeyboardInterrupt:
        return int(signal.SIGINT)
    except RuntimeError as error:
        result = str(error)
    except BrokenPipeError:  # e.g. `ros2 topic echo ... | head`
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 0
    except Exception as error:  # noqa: BLE001
        # rclpy's signal handler (SIGINT, SIGTERM) shut the context down under a spin.
        if type(error).__name__ != 'ExternalShutdownException':
            raise
        return int(signal.SIGINT)
    if isinstance(result, str):
        print(result, file=sys.stderr)
        return 1
    return int(result or 0)


def main(argv=None):
    """Parse ``argv`` (default: sys.argv[1:]) and run the verb."""
    argv = sys.argv[1:] if argv is None else argv
    parser = build_parser(_requested_verb(argv))
    args = parser.parse_args(argv)
    if not hasattr(args, '_main'):
        parser.print_help(sys.stderr)
        return 2
    return run_verb(args)
