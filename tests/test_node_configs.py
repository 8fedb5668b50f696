"""Each node's YAML file under <pkg>/config matches what the node declares.

The YAML files are what users edit on the robot; a key the node does not
declare would be silently ignored, and a value out of the declared range
would stop the node. Regenerate with scripts/write_node_configs.py.
"""
from pathlib import Path

import pytest
import yaml

ROOT = Path(__file__).resolve().parent.parent


def all_nodes(writer):
    return [(pkg, node, module) for pkg, nodes in writer.NODES.items() for node, module in nodes.items()]


def test_every_node_executable_has_a_yaml_file(writer):
    setup_text = {pkg: (ROOT / 'ros2_ws' / 'src' / pkg / 'setup.py').read_text() for pkg in writer.NODES}
    for pkg, node, module in all_nodes(writer):
        assert f"'{node} = {module}:main'" in setup_text[pkg], f'{node} is not a console script of {pkg}'
        assert (ROOT / 'ros2_ws' / 'src' / pkg / 'config' / f'{node}.yaml').is_file()


def test_yaml_values_are_declared_and_allowed(writer):
    for pkg, node, module in all_nodes(writer):
        specs = {s.name: s for s in writer.node_specs(module)}
        data = yaml.safe_load((ROOT / 'ros2_ws' / 'src' / pkg / 'config' / f'{node}.yaml').read_text())
        params = data[f'/**/{node}']['ros__parameters']
        assert set(params) == set(specs), f'{node}.yaml keys differ from the declarations'
        for name, value in params.items():
            specs[name].check(value)   # raises ParameterError when out of range


def test_yaml_defaults_match_the_declarations(writer):
    """After a default changes in code, the YAML must be regenerated (or deliberately differ: not here)."""
    for pkg, node, module in all_nodes(writer):
        specs = writer.node_specs(module)
        text = (ROOT / 'ros2_ws' / 'src' / pkg / 'config' / f'{node}.yaml').read_text()
        assert text == writer.render(node, specs), f'{node}.yaml is stale: run scripts/write_node_configs.py'
