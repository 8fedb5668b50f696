"""A thread that calls a function once per period on the steady clock (the sim's real-time pacing).

``fn(now)`` gets the monotonic time [s] it was woken at; what to do with
late wake-ups (step the periods that are due, count them) is the caller's
business (BridgeCore.step_realtime). The thread sleeps to absolute deadlines
(no drift); after a stall of more than ``resync_periods`` it starts again
from now instead of firing in a burst.
"""
from __future__ import annotations

import ctypes
import threading
import time
from typing import Callable


def name_os_thread(name: str) -> None:
    """Give the calling thread its name in the OS too (top -H, /proc/<pid>/task/*/comm; Linux only)."""
    try:
        libc = ctypes.CDLL(None)
        libc.prctl(15, name.encode()[:15], 0, 0, 0)      # PR_SET_NAME
    except (OSError, AttributeError):
        pass


class PeriodThread:
    """Start with :meth:`start`, stop (and join) with :meth:`stop`."""

    def __init__(self, period: float, fn: Callable[[float], None], name: str = 'period',
                 resync_periods: int = 100):
        if not period > 0.0:
            raise ValueError(f'period must be > 0 s, got {period!r}')
        self.period = float(period)
        self.fn = fn
        self.resync = resync_periods * self.period
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, name=name, daemon=True)

    def start(self) -> None:
        self._thread.start()

    def stop(self) -> None:
        self._stop.set()
        if self._thread.is_alive() and threading.current_thread() is not self._thread:
            self._thread.join(timeout=2.0)

    def _run(self) -> None:
        name_os_thread(self._thread.name)
        deadline = time.monotonic()
        while not self._stop.is_set():
            now = time.monotonic()
            self.fn(now)
            deadline += self.period
            now = time.monotonic()
            if now - deadline > self.resync:
                deadline = now
            elif deadline > now:
                time.sleep(deadline - now)
