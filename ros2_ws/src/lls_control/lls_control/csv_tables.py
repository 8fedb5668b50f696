"""The package's CSV tables (the gait table, the brake plans): '#' comment lines, a header row that names
the columns, then one row of numbers per entry."""
from __future__ import annotations

import csv
from contextlib import contextmanager
from importlib import resources
from pathlib import Path
from typing import Iterator, Sequence


def read_rows(path, columns: Sequence[str], what: str) -> list:
    """The rows of ``path`` as lists of floats, after checking the header against ``columns``. Errors
    name the file and line; ``what`` names the table (e.g. "gait table")."""
    path = Path(path)
    with path.open(newline="") as fh:
        reader = csv.reader(row for row in fh if not row.lstrip().startswith("#"))
        header = next(reader, None)
        if header is None:
            raise ValueError(f"{path}: empty {what} file")
        header = [h.strip() for h in header]
        if tuple(header) != tuple(columns):
            raise ValueError(f"{path}: header {header} != expected {list(columns)}")
        rows = []
        for lineno, row in enumerate(reader, start=2):
            if not row:
                continue
            if len(row) != len(columns):
                raise ValueError(f"{path}:{lineno}: {len(row)} columns, expected {len(columns)}")
            try:
                rows.append([float(x) for x in row])
            except ValueError as exc:
                raise ValueError(f"{path}:{lineno}: {exc}") from None
    return rows


@contextmanager
def packaged(name: str) -> Iterator[Path]:
    """The path of ``lls_control/data/<name>``, the file shipped with the package."""
    with resources.as_file(resources.files("lls_control").joinpath("data", name)) as path:
        yield path


def write_rows(path, columns: Sequence[str], rows, comment: str = "") -> None:
    """Write a table :func:`read_rows` reads: ``comment``'s lines as '#' lines, the header, the rows."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    with path.open("w", newline="") as fh:
        for line in comment.splitlines():
            fh.write(f"# {line}\n")
        writer = csv.writer(fh)
        writer.writerow(columns)
        writer.writerows(rows)
