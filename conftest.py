"""The two phases of scripts/test.sh, chosen by LLS_TEST_PHASE (unset: every test).

* ``parallel``: the packages' own unit tests (ros2_ws/src/*/test), two at a time
  (pytest-xdist): pure code, no ROS, nothing measured against the wall clock.
* ``serial``: the rest, one at a time: the system tests (tests/: real nodes,
  the CLI, real time) and the unit tests marked ``wall_clock`` (a pty,
  threads, a loop in real time), which must have the machine's 2 cores to
  themselves.
"""
import os
from pathlib import Path

import pytest

SYSTEM_TESTS = Path(__file__).resolve().parent / 'tests'
PHASES = ('parallel', 'serial')


def runs_alone(item) -> bool:
    """Whether ``item`` must not share the machine with another test."""
    return (SYSTEM_TESTS in Path(str(item.path)).parents
            or item.get_closest_marker('wall_clock') is not None
            or item.get_closest_marker('ros') is not None)


def pytest_collection_modifyitems(config, items):
    phase = os.environ.get('LLS_TEST_PHASE', '')
    if not phase:
        return
    if phase not in PHASES:
        raise pytest.UsageError(f'LLS_TEST_PHASE = {phase!r}: expected one of {", ".join(PHASES)} (or unset)')
    serial = phase == 'serial'
    keep = [item for item in items if runs_alone(item) == serial]
    drop = [item for item in items if runs_alone(item) != serial]
    if drop:
        config.hook.pytest_deselected(items=drop)
        items[:] = keep
