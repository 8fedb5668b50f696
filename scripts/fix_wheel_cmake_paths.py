#!/usr/bin/env python3
"""Rewrite the build-host paths baked into the PyPI ROS 2 wheels' CMake files.

The ``ros-jazzy-*`` wheels export CMake targets that name the include
directories of the machine that built them, so configuring any package that
depends on ``std_msgs`` fails with::

    Imported target "std_msgs::std_msgs__rosidl_generator_py" includes
    non-existent path "/opt/python/cp311-cp311/include/python3.11"

This script replaces, in every ``*.cmake`` file under ``<venv>/share``, those
build-host paths with this interpreter's Python include directory and numpy's
include directory. It is idempotent: a second run finds nothing to change.

Usage: ``fix_wheel_cmake_paths.py VENV`` (run with the venv's python).
"""
import sys
import sysconfig
from pathlib import Path

BUILD_HOST_PYTHON_INCLUDE = '/opt/python/cp311-cp311/include/python3.11'
BUILD_HOST_NUMPY_INCLUDE = (
    '/opt/python/cp311-cp311/lib/python3.11/site-packages/numpy/_core/include')


def replacements():
    """Map each build-host path to the path on this machine."""
    import numpy
    return {
        BUILD_HOST_NUMPY_INCLUDE: numpy.get_include(),
        BUILD_HOST_PYTHON_INCLUDE: sysconfig.get_paths()['include'],
    }


def fix_tree(share_dir: Path) -> int:
    """Rewrite every *.cmake under share_dir; return how many files changed."""
    changed = 0
    table = replacements()
    for path in share_dir.rglob('*.cmake'):
        text = path.read_text(encoding='utf-8', errors='surrogateescape')
        new = text
        for old, repl in table.items():  # numpy first: it contains the other
            new = new.replace(old, repl)
        if new != text:
            path.write_text(new, encoding='utf-8', errors='surrogateescape')
            changed += 1
    return changed


def main(argv=None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    if len(argv) != 1:
        print('usage: fix_wheel_cmake_paths.py VENV', file=sys.stderr)
        return 2
    share = Path(argv[0]) / 'share'
    if not share.is_dir():
        print(f'fix_wheel_cmake_paths: {share} does not exist; '
              'install the requirements first', file=sys.stderr)
        return 1
    changed = fix_tree(share)
    print(f'    {changed} CMake file(s) rewritten' if changed else '    up to date')
    return 0


if __name__ == '__main__':
    sys.exit(main())
