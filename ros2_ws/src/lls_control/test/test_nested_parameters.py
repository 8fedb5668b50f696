"""Parameters generated from one nested dataclass: names by path, knobs' ranges, the groups' checks."""
from dataclasses import dataclass, field

import pytest

from lls_control.knobs import knob
from lls_control.nodes.nested_parameters import build, parameter_specs
from lls_control.nodes.parameters import ParameterError


@dataclass(frozen=True)
class Lead:
    up: float = knob(0.2, 'lead up [m/s]', 0.001, 1.0)
    down: float = knob(0.06, 'lead down [m/s]', 0.001, 1.0)
    samples: int = 8                      # no knob: no parameter, kept as it is

    def __post_init__(self):
        if self.down > self.up:
            raise ValueError(f'needs down <= up, got {self.down} > {self.up}')


@dataclass(frozen=True)
class Transition:
    enabled: bool = knob(True, 'transitions on')
    lead: Lead = field(default_factory=Lead)
    slow_lead: Lead = Lead(0.1, 0.05)     # a group whose defaults are not its class's


@dataclass(frozen=True)
class Planner:
    source: str = knob('previous', 'which lift-off', choices=('previous', 'same'))
    transition: Transition = field(default_factory=Transition)


def test_names_are_the_fields_paths_with_their_ranges_and_defaults():
    specs = {s.name: s for s in parameter_specs(Planner(), tunable={'transition.lead.down'})}
    assert list(specs) == ['source', 'transition.enabled', 'transition.lead.up', 'transition.lead.down',
                           'transition.slow_lead.up', 'transition.slow_lead.down']
    up = specs['transition.lead.up']
    assert (up.default, up.minimum, up.maximum, up.read_only) == (0.2, 0.001, 1.0, True)
    assert specs['transition.lead.down'].read_only is False
    assert (specs['transition.slow_lead.up'].default, specs['transition.slow_lead.down'].default) == (0.1, 0.05)
    assert specs['source'].choices == ('previous', 'same')
    with pytest.raises(ParameterError, match="'transition.lead.up' = 2.0 is out of range: allowed \\[0.001, 1\\]"):
        up.check(2.0)


def test_build_makes_the_nested_set_from_flat_values_and_ignores_other_names():
    values = {'source': 'same', 'transition.enabled': False, 'transition.lead.up': 0.3,
              'transition.lead.down': 0.1, 'transition.slow_lead.up': 0.2, 'transition.slow_lead.down': 0.01,
              'robot': 'another node-level parameter'}
    assert build(Planner(), values) == Planner('same', Transition(False, Lead(0.3, 0.1), Lead(0.2, 0.01)))
    defaults = {s.name: s.default for s in parameter_specs(Planner())}
    assert build(Planner(), defaults) == Planner()
    assert build(Planner(), defaults).transition.lead.samples == 8


def test_a_combination_a_group_refuses_names_the_group():
    values = {'source': 'same', 'transition.enabled': True, 'transition.lead.up': 0.1,
              'transition.lead.down': 0.2, 'transition.slow_lead.up': 0.1, 'transition.slow_lead.down': 0.05}
    with pytest.raises(ParameterError, match=r'^parameters transition\.lead\.\*: needs down <= up, got 0\.2 > 0\.1'):
        build(Planner(), values)
