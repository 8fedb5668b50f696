"""Declaring node parameters with descriptors, ranges and clear start-up errors.

Every node of the stack declares its parameters from a list of
:class:`ParamSpec`. Each becomes a ROS parameter with a description and,
for numbers, a ``floating_point_range`` / ``integer_range`` in its descriptor
(so ``ros2 param describe`` shows the allowed range), and is checked at start:
a wrong type or a value outside the range raises :class:`ParameterError`,
whose one-line message names the parameter, the value and the allowed range.
Nodes catch it in ``main()``, log it and exit non-zero (see
:func:`lls_control.nodes.node_main.run_node`).

Integers are accepted where a float is expected (``-p omega:=3`` is 3.0), as
users expect from the command line.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Optional, Sequence

from rcl_interfaces.msg import FloatingPointRange, IntegerRange, ParameterDescriptor
from rclpy.parameter import Parameter


class ParameterError(ValueError):
    """A parameter given to a node is of the wrong type or out of range."""


@dataclass(frozen=True)
class ParamSpec:
    """One node parameter: name, default, meaning and allowed values.

    ``minimum``/``maximum`` bound numbers (inclusive); ``choices`` lists the
    allowed strings; ``read_only`` parameters cannot change after start.
    """

    name: str
    default: Any
    description: str
    minimum: Optional[float] = None
    maximum: Optional[float] = None
    choices: Optional[Sequence[str]] = None
    read_only: bool = True

    def allowed(self) -> str:
        """The allowed values, as a user would read them."""
        if self.choices is not None:
            return 'one of ' + ', '.join(repr(c) for c in self.choices)
        if self.minimum is not None or self.maximum is not None:
            fmt = (lambda v: str(int(v))) if isinstance(self.default, int) else (lambda v: f'{v:g}')
            lo = '-inf' if self.minimum is None else fmt(self.minimum)
            hi = 'inf' if self.maximum is None else fmt(self.maximum)
            return f'[{lo}, {hi}]'
        return f'a {type(self.default).__name__}'

    def descriptor(self) -> ParameterDescriptor:
        """The ROS descriptor: description, range, read-only flag."""
        desc = ParameterDescriptor(
            description=f'{self.description} (allowed: {self.allowed()})',
            read_only=self.read_only,
            dynamic_typing=True,
        )
        if isinstance(self.default, float) and (
                self.minimum is not None or self.maximum is not None):
            desc.floating_point_range = [FloatingPointRange(
                from_value=-math.inf if self.minimum is None else float(self.minimum),
                to_value=math.inf if self.maximum is None else float(self.maximum),
                step=0.0)]
        elif isinstance(self.default, int) and not isinstance(self.default, bool) and (
                self.minimum is not None or self.maximum is not None):
            desc.integer_range = [IntegerRange(
                from_value=-2**63 if self.minimum is None else int(self.minimum),
                to_value=2**63 - 1 if self.maximum is None else int(self.maximum),
                step=1)]
        return desc

    def check(self, value: Any) -> Any:
        """Return value coerced to the default's type, or raise ParameterError."""
        want = type(self.default)
        if want is float and isinstance(value, int) and not isinstance(value, bool):
            value = float(value)
        if want is list and isinstance(value, (list, tuple)):
            value = list(value)
        if not isinstance(value, want) or (want is not bool and isinstance(value, bool)):
            raise ParameterError(
                f"parameter '{self.name}' = {value!r} has the wrong type: "
                f'expected {want.__name__}, allowed {self.allowed()}')
        if self.choices is not None and value not in self.choices:
            raise ParameterError(
                f"parameter '{self.name}' = {value!r} is not allowed: "
                f'expected {self.allowed()}')
        if isinstance(value, (int, float)) and not isinstance(value, bool):
            if math.isnan(value) or (self.minimum is not None and value < self.minimum) or (
                    self.maximum is not None and value > self.maximum):
                raise ParameterError(
                    f"parameter '{self.name}' = {value!r} is out of range: "
                    f'allowed {self.allowed()}')
        return value


def declare_parameters(node, specs: Sequence[ParamSpec]) -> dict:
    """Declare every spec on node; return {name: checked value}.

    Raises ParameterError (one line, naming the parameter and the allowed
    range) for the first bad value. The range goes into the descriptor only
    after our own check, so the user sees our message, not rclpy's.
    """
    values = {}
    for spec in specs:
        full = spec.descriptor()
        bare = ParameterDescriptor(description=full.description, dynamic_typing=True)
        param = node.declare_parameter(spec.name, spec.default, bare)
        values[spec.name] = spec.check(param.value)
        if full.floating_point_range or full.integer_range or full.read_only:
            if isinstance(values[spec.name], float) and not isinstance(param.value, float):
                node.set_parameters([Parameter(spec.name, value=values[spec.name])])
            node.set_descriptor(spec.name, full)
    return values
