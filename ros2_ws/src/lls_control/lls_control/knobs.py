"""What a user may set on a parameter set: each dataclass field's meaning and allowed values, written once.

A pure core's parameter dataclass declares a field with :func:`knob` instead of a bare default::

    @dataclass(frozen=True)
    class SpeedRamp:
        decel: float = knob(0.01, 'largest decrease of the gait speed per stance [m/s]', 0.0001, 1.0)

The field stays an ordinary dataclass field (no ROS here). A node turns a
nested set of such dataclasses (lls_control.planner_config.PlannerConfig)
into its ROS parameters with
:func:`lls_control.nodes.nested_parameters.parameter_specs`, which names them
by their path (``transition.lead_up``), and builds the set back from the
values it was given with :func:`~lls_control.nodes.nested_parameters.build`.
Fields without a knob are not parameters: they keep their default.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Optional, Sequence

#: the key of a field's metadata that holds its Knob
KNOB = 'knob'


@dataclass(frozen=True)
class Knob:
    """A field's meaning and allowed values: ``minimum``/``maximum`` bound numbers (inclusive),
    ``choices`` lists allowed strings."""

    description: str
    minimum: Optional[float] = None
    maximum: Optional[float] = None
    choices: Optional[Sequence[str]] = None


def knob(default: Any, description: str, minimum: Optional[float] = None, maximum: Optional[float] = None,
         *, choices: Optional[Sequence[str]] = None):
    """A dataclass field with ``default`` and its :class:`Knob`."""
    return field(default=default, metadata={KNOB: Knob(description, minimum, maximum, choices)})
