"""The robot's design file (robot.yaml, installed with this package) and its variants.

The file holds one mapping ``robot`` (the sections body, leg, hips, casters, numerics, gyro,
terrain, claws) and ``variants``: named sets of changes to those sections (``climbing``: the
30 mm crank of docs/slopes.md).
"""
from __future__ import annotations

import functools
from pathlib import Path
from typing import Optional

import yaml

#: The packaged design: the robot every node, board CONFIG and simulation uses unless given another.
ROBOT_FILE = Path(__file__).resolve().parent / 'robot.yaml'


def _read(path: Path) -> dict:
    """The file's mapping; the packaged file is read once per process (it does not change under it)."""
    return _read_packaged() if path == ROBOT_FILE else _read_file(path)


@functools.lru_cache(maxsize=1)
def _read_packaged() -> dict:
    return _read_file(ROBOT_FILE)


def _read_file(path: Path) -> dict:
    with path.open() as fh:
        data = yaml.load(fh, Loader=getattr(yaml, 'CSafeLoader', yaml.SafeLoader)) or {}
    if not isinstance(data, dict):
        raise ValueError(f'{path}: a robot design is a mapping, got {type(data).__name__}')
    return data


def robot_sections(path: Optional[str] = None, variant: Optional[str] = None) -> dict:
    """The ``robot`` sections of the design at ``path`` ('' or None: :data:`ROBOT_FILE`), with a variant's changes.

    A fresh dict each call (the caller may change it); ValueError naming the variant if the file has
    no such variant.
    """
    data = _read(Path(path) if path else ROBOT_FILE)
    sections = {name: dict(values) for name, values in data.get('robot', data).items()
                if isinstance(values, dict)}
    if variant:
        variants = data.get('variants', {})
        if variant not in variants:
            raise ValueError(f"robot design {path or ROBOT_FILE}: no variant {variant!r} "
                             f"(it has: {', '.join(sorted(variants)) or 'none'})")
        for name, changes in variants[variant].items():
            sections.setdefault(name, {}).update(changes)
    return sections
