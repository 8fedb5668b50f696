"""A node's parameters from one nested dataclass: flat ROS names generated from the fields' paths.

:func:`parameter_specs` walks a dataclass instance (the defaults): a field
declared with :func:`lls_control.knobs.knob` becomes one :class:`ParamSpec`
named by its path (``transition.lead_up``; a YAML parameter file nests it as
``transition: {lead_up: ...}``), with the instance's value as its default; a
field that holds a dataclass adds that one's knobs under its name; a field
without a knob is no parameter. :func:`build` makes the set back from the
values the node was given, each group through its own ``__post_init__``
check: a combination a group refuses stops the node with the group's name.
"""
from __future__ import annotations

import dataclasses
from typing import Any, Collection, Dict, Tuple

from lls_control.knobs import KNOB
from lls_control.nodes.parameters import ParameterError, ParamSpec


def _is_group(value: Any) -> bool:
    return dataclasses.is_dataclass(value) and not isinstance(value, type)


def parameter_specs(defaults: Any, tunable: Collection[str] = (), prefix: str = '') -> Tuple[ParamSpec, ...]:
    """One ParamSpec per knob of the dataclass instance ``defaults`` and of the groups it holds, named
    ``prefix`` + the path; the names in ``tunable`` may change while the node runs (the node applies
    them), every other one is read-only."""
    specs = []
    for f in dataclasses.fields(defaults):
        name, value = prefix + f.name, getattr(defaults, f.name)
        if _is_group(value):
            specs.extend(parameter_specs(value, tunable, name + '.'))
        elif KNOB in f.metadata:
            k = f.metadata[KNOB]
            specs.append(ParamSpec(name, value, k.description, k.minimum, k.maximum, k.choices,
                                   read_only=name not in tunable))
    return tuple(specs)


def build(defaults: Any, values: Dict[str, Any], prefix: str = ''):
    """``defaults`` with every knob's value from the flat ``values`` (name -> checked value; names of
    other parameters are ignored); ParameterError naming the group whose check refused the combination."""
    changes = {}
    for f in dataclasses.fields(defaults):
        name, value = prefix + f.name, getattr(defaults, f.name)
        if _is_group(value):
            changes[f.name] = build(value, values, name + '.')
        elif KNOB in f.metadata:
            changes[f.name] = values[name]
    try:
        return dataclasses.replace(defaults, **changes)
    except ValueError as exc:
        raise ParameterError(f'parameters {prefix[:-1]}.*: {exc}' if prefix else f'parameters: {exc}') from None
