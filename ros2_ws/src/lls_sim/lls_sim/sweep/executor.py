"""``run_tasks``: one function over many argument tuples, on a local process pool or a Dask cluster.

The local pool (``concurrent.futures.ProcessPoolExecutor``) is the default and
needs nothing beyond the standard library. Given a scheduler address
(``tcp://HOST:PORT``, a running ``dask scheduler`` with its workers, or a
``distributed.LocalCluster``'s ``scheduler_address``) the same tasks go to
that cluster through ``distributed.Client``; Dask is imported only then.
The function and its arguments must be picklable (module-level functions and
dataclasses), and every task must be deterministic in its arguments: the
results do not depend on where a task ran or in which order they came back.
"""
from __future__ import annotations

import os
from concurrent.futures import ProcessPoolExecutor, as_completed
from typing import Callable, Iterator, Optional, Sequence, Tuple

from .progress import Progress


def default_workers() -> int:
    """Local worker processes: the machine's cores, at most 2 (this project's machines)."""
    return max(1, min(2, os.cpu_count() or 1))


def _local(func: Callable, args: Sequence[tuple], workers: int) -> Iterator[Tuple[int, object]]:
    if workers <= 1:
        for i, a in enumerate(args):
            yield i, func(*a)
        return
    with ProcessPoolExecutor(max_workers=workers) as pool:
        futures = {pool.submit(func, *a): i for i, a in enumerate(args)}
        try:
            for fut in as_completed(futures):
                yield futures[fut], fut.result()
        finally:
            for fut in futures:
                fut.cancel()


def _dask(func: Callable, args: Sequence[tuple], scheduler: str) -> Iterator[Tuple[int, object]]:
    try:
        from distributed import Client
        from distributed import as_completed as dask_completed
    except ImportError as exc:       # pragma: no cover - dask is in requirements-python.txt
        raise RuntimeError(f"--scheduler {scheduler} needs Dask distributed (pip install distributed): {exc}") from None
    with Client(scheduler, timeout="10s") as client:
        futures = [client.submit(func, *a, pure=False) for a in args]
        index = {f.key: i for i, f in enumerate(futures)}
        try:
            for fut in dask_completed(futures):
                yield index[fut.key], fut.result()
        finally:
            client.cancel(futures)


def completed(func: Callable, args: Sequence[tuple], workers: Optional[int] = None,
              scheduler: Optional[str] = None) -> Iterator[Tuple[int, object]]:
    """(index, result) of each task as it finishes: locally on ``workers`` processes, or on ``scheduler``."""
    if scheduler:
        return _dask(func, args, scheduler)
    return _local(func, args, default_workers() if workers is None else int(workers))


def run_tasks(func: Callable, args: Sequence[tuple], workers: Optional[int] = None, label: str = "tasks",
              progress=None, scheduler: Optional[str] = None, unit: str = "task",
              on_result: Optional[Callable[[int, object], None]] = None, already_done: int = 0) -> list:
    """``[func(*a) for a in args]``, computed in parallel, with a progress bar on ``progress`` (a stream).

    ``on_result(index, result)`` is called as each one arrives (e.g. to append it to a checkpoint);
    ``already_done``: tasks of the sweep done before (resumed from a checkpoint), counted in the bar.
    """
    results = [None] * len(args)
    bar = Progress(label, len(args) + already_done, progress, unit, initial=already_done)
    try:
        for i, result in completed(func, args, workers, scheduler):
            results[i] = result
            if on_result is not None:
                on_result(i, result)
            bar.advance()
    finally:
        bar.close()
    return results


def run_resumable(func: Callable, args: Sequence[tuple], checkpoint, label: str, progress=None,
                  workers: Optional[int] = None, scheduler: Optional[str] = None, unit: str = "task") -> list:
    """The tasks of ``args`` not yet in ``checkpoint`` (a :class:`.checkpoint.CsvCheckpoint` keyed by
    task index), each row added as it comes; then every task's row (a dict of strings), in order."""
    todo = [i for i in range(len(args)) if not checkpoint.done(i)]
    run_tasks(func, [args[i] for i in todo], workers, label, progress, scheduler, unit=unit,
              on_result=lambda k, row: checkpoint.add(todo[k], row), already_done=len(args) - len(todo))
    return [checkpoint.rows[i] for i in range(len(args))]
