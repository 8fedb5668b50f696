"""Real-time process settings for the nodes on the 1 kHz path (no rclpy here).

On the robot's computer (and on this 2-core machine) a 1 kHz Python graph is
at the mercy of the scheduler and of Python's cyclic garbage collector: a
normal-priority process is preempted by anything else that runs, and a full
collection of a heap holding MuJoCo, numpy and rclpy walks every object.

- :func:`freeze_heap` moves everything allocated while the node was built into
  the collector's permanent generation (``gc.freeze``), so later collections
  only look at young objects (the messages of the last few ticks).
- :func:`set_fifo_priority` puts every thread of the process (the Python
  thread and the middleware's receive threads) under ``SCHED_FIFO`` at the
  given priority, as ``chrt -f -a -p`` would. It needs CAP_SYS_NICE or an
  rtprio limit (``ulimit -r``); without them it changes nothing and says so.

``run_nodes`` (node_main) applies both when ``$LLS_RT_PRIORITY`` is set
(scripts/run_stack.sh ``--rt-priority``); the kernel's real-time throttling
(``/proc/sys/kernel/sched_rt_runtime_us``, 95 % by default) keeps the rest of
the machine alive even if a FIFO thread spun.
"""
from __future__ import annotations

import gc
import os
from typing import Optional

#: Environment variable read by node_main: SCHED_FIFO priority 1..99, unset or 'off' for none.
PRIORITY_ENV = 'LLS_RT_PRIORITY'


def freeze_heap() -> None:
    """Collect once, then move every live object out of the collector's reach (``gc.freeze``)."""
    gc.collect()
    gc.freeze()


def priority_from_env(environ=os.environ) -> Optional[int]:
    """The FIFO priority asked for in ``$LLS_RT_PRIORITY``, None for none; ValueError if malformed."""
    raw = environ.get(PRIORITY_ENV, '').strip().lower()
    if raw in ('', 'off', '0'):
        return None
    try:
        value = int(raw)
    except ValueError:
        raise ValueError(f'{PRIORITY_ENV} must be an integer in [1, 99] or "off", got {raw!r}') from None
    if not 1 <= value <= 99:
        raise ValueError(f'{PRIORITY_ENV} must be an integer in [1, 99] or "off", got {value}')
    return value


def process_threads() -> list[int]:
    """Thread ids of this process (Linux /proc)."""
    return sorted(int(t) for t in os.listdir('/proc/self/task'))


def set_fifo_priority(priority: int) -> tuple[int, str]:
    """SCHED_FIFO at ``priority`` for every thread of this process: (threads changed, message)."""
    param = os.sched_param(priority)
    changed, refused = 0, ''
    for tid in process_threads():
        try:
            if os.sched_getscheduler(tid) == os.SCHED_FIFO and os.sched_getparam(tid).sched_priority == priority:
                continue
            os.sched_setscheduler(tid, os.SCHED_FIFO, param)
            changed += 1
        except ProcessLookupError:      # the thread ended meanwhile
            continue
        except PermissionError as err:
            refused = str(err)
            break
    if refused:
        return changed, (f'SCHED_FIFO {priority} not permitted ({refused}); running at normal priority '
                         '(needs CAP_SYS_NICE or `ulimit -r`)')
    return changed, f'SCHED_FIFO priority {priority} on {changed} thread(s)'
