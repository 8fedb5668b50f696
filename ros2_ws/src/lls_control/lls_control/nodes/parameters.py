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

A spec with ``read_only=False`` is a tunable: ``ros2 param set`` may change it
while the node runs. :class:`LiveTuning` reviews such a change with the same
check as at start (and a node's own check of several values together), so a
bad value is refused with its range and the node keeps the old one; a good one
goes to the node's ``apply``, which hands it to the node's core (it takes
effect at the next plan). Everything else stays read-only, and its
description says so.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Callable, Dict, Optional, Sequence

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
        when = 'read-only: set at start' if self.read_only else 'tunable while running'
        desc = ParameterDescriptor(
            description=f'{self.description} (allowed: {self.allowed()}; {when})',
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


class LiveTuning:
    """Changes of a node's tunable parameters, reviewed and applied (no rclpy: the node wires it).

    ``values`` is the node's {name: value} (what :func:`declare_parameters` returned); it is kept
    current. ``check_together(values)`` may raise ParameterError for a combination (e.g. c1 + c2);
    ``apply(names)`` is called after a change was accepted, with ``values`` already updated.
    """

    def __init__(self, specs: Sequence[ParamSpec], values: Dict[str, Any],
                 apply: Callable[[set], None],
                 check_together: Optional[Callable[[Dict[str, Any]], None]] = None):
        self.specs = {spec.name: spec for spec in specs}
        self.values = values
        self.apply = apply
        self.check_together = check_together

    @property
    def tunable(self) -> list:
        return sorted(name for name, spec in self.specs.items() if not spec.read_only)

    def review(self, changes: Dict[str, Any]) -> Dict[str, Any]:
        """The checked values of ``changes`` (name -> value); ParameterError names the first bad one.

        A name this node did not declare from a spec (rclpy's own, e.g. use_sim_time) passes
        unchecked; a read-only one is refused (rclpy refuses it first, by its descriptor).
        """
        checked = {}
        for name, value in changes.items():
            spec = self.specs.get(name)
            if spec is None:
                continue
            if spec.read_only:
                raise ParameterError(f"parameter '{name}' is read-only: it is set at start "
                                     f"(tunable: {', '.join(self.tunable) or 'none'})")
            checked[name] = spec.check(value)
        if checked and self.check_together is not None:
            self.check_together({**self.values, **checked})
        return checked

    def commit(self, checked: Dict[str, Any]) -> None:
        """Take reviewed values: the node's dict, then the node's core."""
        if not checked:
            return
        self.values.update(checked)
        self.apply(set(checked))


def enable_live_tuning(node, tuning: LiveTuning) -> None:
    """Wire ``tuning`` to ``node``: the on-set callback reviews, the post-set callback applies.

    A refused set answers ``successful=False`` with the one-line reason (the range), and the
    node keeps its old value.
    """
    from rcl_interfaces.msg import SetParametersResult

    def on_set(params):
        try:
            tuning.review({p.name: p.value for p in params})
        except ParameterError as err:
            return SetParametersResult(successful=False, reason=str(err))
        return SetParametersResult(successful=True)

    def post_set(params):
        tuning.commit(tuning.review({p.name: p.value for p in params}))
        names = ', '.join(f'{p.name} = {p.value!r}' for p in params if p.name in tuning.specs)
        if names:
            node.get_logger().info(f'tuned {names} (from the next plan)')

    node.add_on_set_parameters_callback(on_set)
    node.add_post_set_parameters_callback(post_set)
