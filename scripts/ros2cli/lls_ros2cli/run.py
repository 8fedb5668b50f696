"""``ros2 run <pkg> <exe> [args...]``: exec an executable found via the ament index.

As the real ros2run: the package's prefix is the first one in
AMENT_PREFIX_PATH whose resource index lists it; the executable is any file
named ``<exe>`` with the execute bit under ``<prefix>/lib/<pkg>/`` (searched
recursively, skipping hidden directories). The process is replaced by the
executable (os.execv), so Ctrl-C and PIDs behave as if it had been started
directly. Imports neither rclpy nor any ROS Python package.
"""
import argparse
import os
import shlex
import shutil

from lls_ros2cli import ament_index


def add_arguments(parser):
    """Arguments of ``ros2 run``."""
    parser.add_argument(
        '--prefix',
        help='Prefix command, which should go before the executable. '
             'Command must be wrapped in quotes if it contains spaces '
             "(e.g. --prefix 'gdb -ex run --args').")
    parser.add_argument('package_name', help='Name of the ROS package')
    parser.add_argument('executable_name', help='Name of the executable')
    parser.add_argument(
        'argv', nargs=argparse.REMAINDER,
        help='Pass arbitrary arguments to the executable')


def executable_paths(package_name, environ=None):
    """Executable files under ``<prefix>/lib/<pkg>``; None if the package is unknown."""
    prefix = ament_index.package_prefix(package_name, environ)
    if prefix is None:
        return None
    base = os.path.join(prefix, 'lib', package_name)
    found = []
    for dirpath, dirnames, filenames in os.walk(base):
        dirnames[:] = sorted(d for d in dirnames if not d.startswith('.'))
        for filename in sorted(filenames):
            path = os.path.join(dirpath, filename)
            if os.access(path, os.X_OK):
                found.append(path)
    return found


def find_executable(package_name, executable_name, environ=None):
    """The path of the executable; raises RuntimeError as the real tool would."""
    paths = executable_paths(package_name, environ)
    if paths is None:
        raise RuntimeError(f"Package '{package_name}' not found")
    matches = [p for p in paths if os.path.basename(p) == executable_name]
    if len(matches) > 1:
        raise RuntimeError(
            'Multiple executables found:' + ''.join(f'\n- {p}' for p in matches))
    return matches[0] if matches else None


def command_line(path, argv, prefix=None):
    """argv for exec: the optional prefix command, the executable, its arguments."""
    return (shlex.split(prefix) if prefix else []) + [path] + list(argv)


def main(args):
    """Resolve and exec; returns only on error."""
    path = find_executable(args.package_name, args.executable_name)
    if path is None:
        return 'No executable found'
    cmd = command_line(path, args.argv, args.prefix)
    program = cmd[0] if os.sep in cmd[0] else shutil.which(cmd[0])
    if program is None:
        return f"Prefix command '{cmd[0]}' not found"
    os.execv(program, cmd)
