"""Checks shared by the parameter dataclasses of the control laws."""
from __future__ import annotations

import math
from typing import Iterable


def check_finite_fields(obj, names: Iterable[str]) -> None:
    """Raise ValueError naming ``<Class>.<field>`` for the first field that is not a finite number."""
    for name in names:
        value = getattr(obj, name)
        try:
            ok = math.isfinite(float(value))
        except (TypeError, ValueError):
            ok = False
        if not ok:
            raise ValueError(f"{type(obj).__name__}.{name} must be a finite number, got {value!r}")
