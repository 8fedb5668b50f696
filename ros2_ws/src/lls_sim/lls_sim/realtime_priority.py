"""Real-time scheduling for the processes that stand for a processor of their own (a board, the robot's computer).

SCHED_FIFO and locked memory where this user may, else normal scheduling: what was done is
returned as text for the process's log. Linux only.
"""
from __future__ import annotations

import ctypes
import os
import subprocess

#: SCHED_FIFO priorities of a hardware-in-the-loop rig on a shared machine: the emulator stands for
#: the board's own processor, the host side (bridge, controllers) for the robot's own computer,
#: above other real-time work (the graph's nodes take 10 by default, run_stack.sh --rt-priority).
EMULATOR_PRIORITY = 20
HOST_PRIORITY = 15

MCL_CURRENT, MCL_FUTURE = 1, 2


def chrt_prefix(priority: int = HOST_PRIORITY) -> list:
    """``['chrt', '-f', N]`` to start a command at SCHED_FIFO N where this user may, else []."""
    ok = subprocess.run(['chrt', '-f', str(priority), 'true'], capture_output=True).returncode == 0
    return ['chrt', '-f', str(priority)] if ok else []


def lock_memory() -> bool:
    """mlockall: no page of this process is reclaimed or swapped (a page-in stalls the 1 ms loop)."""
    try:
        libc = ctypes.CDLL(None, use_errno=True)
        return libc.mlockall(MCL_CURRENT | MCL_FUTURE) == 0
    except (OSError, AttributeError):
        return False


def set_priority(priority: int) -> str:
    """Real-time scheduling and locked memory for this process, if allowed; what was done."""
    if priority <= 0:
        return 'normal scheduling'
    try:
        os.sched_setscheduler(0, os.SCHED_FIFO, os.sched_param(priority))
    except (PermissionError, OSError) as err:
        return f'normal scheduling (SCHED_FIFO {priority} not allowed: {err.strerror})'
    return f'SCHED_FIFO priority {priority}' + (', memory locked' if lock_memory() else '')
