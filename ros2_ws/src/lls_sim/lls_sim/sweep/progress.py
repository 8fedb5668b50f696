"""Progress of a sweep: a tqdm bar with an ETA on a terminal, one summary line in a log, nothing if silent."""
from __future__ import annotations

import io
import os
import time

from tqdm import tqdm


def is_terminal(stream) -> bool:
    isatty = getattr(stream, "isatty", None)
    try:
        return bool(isatty and isatty())
    except ValueError:   # a closed stream
        return False


def terminal_size(stream) -> tuple:
    """(columns, lines) of the terminal; 80x24 where it reports 0 (a pty never sized), where tqdm draws nothing."""
    try:
        size = os.get_terminal_size(stream.fileno())
        return size.columns or 80, size.lines or 24
    except (AttributeError, OSError, ValueError, io.UnsupportedOperation):
        return 80, 24


class Progress:
    """Items done of a sweep on ``stream`` (None: silent).

    On a terminal a tqdm bar (items, elapsed, ETA, rate); on anything else (a
    log, a pipe) no bar, and one line when the sweep ends (or fails).
    """

    def __init__(self, label: str, total: int, stream, unit: str = "row", initial: int = 0) -> None:
        self.label, self.total, self.stream, self.unit = label, total, stream, unit
        self.t0 = time.perf_counter()
        self.done = initial
        self.bar = None
        if stream is not None and is_terminal(stream):
            columns, lines = terminal_size(stream)
            self.bar = tqdm(total=total, initial=initial, desc=label, unit=unit, file=stream, ncols=columns,
                            nrows=lines)

    def advance(self) -> None:
        self.done += 1
        if self.bar is not None:
            self.bar.update(1)

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()
        elif self.stream is not None:
            self.stream.write(f"{self.label}: {self.done}/{self.total} {self.unit}s in "
                              f"{time.perf_counter() - self.t0:.1f} s\n")
            self.stream.flush()
