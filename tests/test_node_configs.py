"""Each node's YAML file under <pkg>/config matches what the node declares.

The YAML files are what users edit on the robot; a key the node does not
declare would be silently ignored, and a value out of the declared range
would stop the node. Regenerate with scripts/write_node_configs.py.
"""
from pathlib import Path

import yaml

ROOT = Path(__file__).resolve().parent.parent


def all_nodes(writer):
    return [(pkg, node, module) for pkg, nodes in writer.NODES.items() for node, module in nodes.items()]


def node_files(writer, pkg, node, module):
    """(path, the specs it holds) of the node's own file and its profiles."""
    return [(ROOT / 'ros2_ws' / 'src' / pkg / 'config' / f'{stem}.yaml', specs)
            for stem, specs in writer.node_files(node, module).items()]


def test_every_node_executable_has_a_yaml_file(writer):
    setup_text = {pkg: (ROOT / 'ros2_ws' / 'src' / pkg / 'setup.py').read_text() for pkg in writer.NODES}
    for pkg, node, module in all_nodes(writer):
        assert f"'{node} = {module}:main'" in setup_text[pkg], f'{node} is not a console script of {pkg}'
        assert (ROOT / 'ros2_ws' / 'src' / pkg / 'config' / f'{node}.yaml').is_file()


def test_yaml_values_are_declared_and_allowed(writer):
    for pkg, node, module in all_nodes(writer):
        specs = {s.name: s for s in writer.node_specs(module)}
        names = []
        for path, _ in node_files(writer, pkg, node, module):
            params = writer.flat(yaml.safe_load(path.read_text())[f'/**/{node}']['ros__parameters'])
            for name, value in params.items():
                specs[name].check(value)   # raises ParameterError when out of range
            names += list(params)
        assert sorted(names) == sorted(specs), f"{node}'s files' keys differ from the declarations"


def test_yaml_defaults_match_the_declarations(writer):
    """After a default changes in code, the YAML must be regenerated (or deliberately differ: not here)."""
    for pkg, node, module in all_nodes(writer):
        for path, specs in node_files(writer, pkg, node, module):
            what = '' if path.stem == node else f', profile {path.stem}'
            assert path.read_text() == writer.render(node, specs, what), \
                f'{path.name} is stale: run scripts/write_node_configs.py'


def test_the_planners_expert_groups_are_a_profile_of_their_own(writer):
    """The leg_angle_planner's own file holds what a user sets; the gain schedule, speed loop, ramp,
    transition and brake (measured on the robot) are config/gait_tuning.yaml, nested by group."""
    path = ROOT / 'ros2_ws' / 'src' / 'lls_control' / 'config'
    own = yaml.safe_load((path / 'leg_angle_planner.yaml').read_text())['/**/leg_angle_planner']['ros__parameters']
    profile = yaml.safe_load((path / 'gait_tuning.yaml').read_text())['/**/leg_angle_planner']['ros__parameters']
    assert sorted(profile) == ['brake', 'ramp', 'schedule', 'speed_loop', 'transition']
    assert profile['transition']['lead_up'] == 0.2 and profile['schedule']['slow']['c1'] == 0.6
    assert {'speed', 'gains', 'heading', 'gain_schedule'} <= set(own) and not set(own) & set(profile)

