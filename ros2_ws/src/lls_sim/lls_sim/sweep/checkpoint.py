"""A sweep's results as a CSV that grows row by row, so an interrupted sweep resumes from it.

Each row starts with the task's key (its index in the sweep's task list, which
a sweep must build the same way every time). On start the rows already there
are read back and their tasks skipped; a last line cut short by the
interruption is dropped.
"""
from __future__ import annotations

import csv
from pathlib import Path
from typing import Dict, Sequence


class CsvCheckpoint:
    """Rows keyed by task index in ``path``, with the header ``('task',) + columns``."""

    def __init__(self, path, columns: Sequence[str]):
        self.path = Path(path)
        self.columns = ("task",) + tuple(columns)
        self.rows: Dict[int, dict] = {}
        if self.path.exists():
            self._load()
        else:
            self.path.parent.mkdir(parents=True, exist_ok=True)
            self._write_header()

    def _write_header(self) -> None:
        with self.path.open("w", newline="") as fh:
            csv.writer(fh).writerow(self.columns)

    def _load(self) -> None:
        text = self.path.read_text()
        lines = text.splitlines(keepends=True)
        if not lines or tuple(next(csv.reader([lines[0]]))) != self.columns:
            raise ValueError(f"{self.path}: not a checkpoint of this sweep (header {lines[:1]}, expected "
                             f"{list(self.columns)}); remove it or choose another output")
        complete = [line for line in lines[1:] if line.endswith("\n")]
        for row in csv.DictReader([lines[0]] + complete):
            self.rows[int(row["task"])] = row
        if len(complete) != len(lines) - 1:        # a row cut by the interruption: rewrite without it
            self.path.write_text(lines[0] + "".join(complete))

    def done(self, task: int) -> bool:
        return task in self.rows

    def add(self, task: int, values: Sequence) -> None:
        """Append the row of ``task`` (values in the order of ``columns``) and flush it to disk."""
        if len(values) != len(self.columns) - 1:
            raise ValueError(f"{len(values)} values for the {len(self.columns) - 1} columns {list(self.columns[1:])}")
        row = [task] + list(values)
        with self.path.open("a", newline="") as fh:
            csv.writer(fh).writerow(row)
        self.rows[task] = dict(zip(self.columns, (str(v) for v in row)))
