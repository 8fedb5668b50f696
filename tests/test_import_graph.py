"""No import cycles between the workspace's packages, nor between the subpackages of one package.

The imports are read from the sources with ``ast`` (nothing is imported),
every ``import`` and ``from ... import`` anywhere in a module, inside
functions too: a lazy import is still a dependency. A module is counted as
its subpackage (``lls_board.framing`` is ``lls_sim.board``); a
module at a package's top level is itself (``lls_sim.stack_layout``).
Cycles are found with the standard library's ``graphlib``.
"""
import ast
import graphlib
from collections import defaultdict
from pathlib import Path

import pytest

SRC = Path(__file__).resolve().parent.parent / 'ros2_ws' / 'src'
PACKAGES = ('lls_board', 'lls_control', 'lls_description', 'lls_msgs_py', 'lls_plant', 'lls_sim')


def module_name(root: Path, path: Path) -> str:
    """``<root>/lls_board/framing.py`` -> ``lls_board.framing`` (``__init__`` -> its package)."""
    parts = list(path.relative_to(root).with_suffix('').parts)
    if parts[-1] == '__init__':
        parts.pop()
    return '.'.join(parts)


def imported_names(tree: ast.AST, module: str, is_package: bool):
    """Every module name ``module`` imports, relative imports resolved against it."""
    here = module.split('.') if is_package else module.split('.')[:-1]
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            yield from (alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ''
            if node.level:
                anchor = here[:len(here) - node.level + 1]
                base = '.'.join(anchor + ([node.module] if node.module else []))
            yield base
            yield from (f'{base}.{alias.name}' for alias in node.names)   # ``from pkg import submodule``


def unit_of(name: str, subpackages: set) -> str:
    """The subpackage a module is counted in, or the top-level module itself."""
    parts = name.split('.')
    if len(parts) >= 2 and '.'.join(parts[:2]) in subpackages:
        return '.'.join(parts[:2])
    return '.'.join(parts[:2]) if len(parts) >= 2 else parts[0]


def dependency_graph(roots: dict, packages) -> dict:
    """``{unit: {unit it imports: a file that does}}`` over the packages' sources.

    ``roots`` maps each package to the directory that holds it (``<src>/lls_sim`` for
    ``lls_sim``, whose sources are in ``<src>/lls_sim/lls_sim``).
    """
    files = {}
    for package, root in roots.items():
        for path in sorted((root / package).rglob('*.py')):
            files[path] = (module_name(root, path), path.name == '__init__.py')
    subpackages = {name for name, is_package in files.values() if is_package and name.count('.') == 1}
    known = set(packages)
    graph = defaultdict(dict)
    for path, (module, is_package) in files.items():
        unit = unit_of(module, subpackages)
        graph.setdefault(unit, {})
        for name in imported_names(ast.parse(path.read_text()), module, is_package):
            if name.split('.')[0] not in known:
                continue
            target = unit_of(name, subpackages)
            # A subpackage's modules import their own package's __init__ without a cycle.
            if target != unit and not unit.startswith(target + '.'):
                graph[unit].setdefault(target, path)
    return graph


def find_cycle(edges: dict):
    """One cycle of the graph ``{node: iterable of nodes}`` as a list of nodes, or None."""
    try:
        graphlib.TopologicalSorter({node: set(targets) for node, targets in edges.items()}).prepare()
    except graphlib.CycleError as error:
        return error.args[1]
    return None


def describe(cycle, graph) -> str:
    # graphlib gives the cycle as [a, ..., a]; name each edge by a file that makes it, whichever way it runs.
    lines = []
    for a, b in zip(cycle, cycle[1:]):
        source, target = (a, b) if b in graph.get(a, {}) else (b, a)
        lines.append(f'  {source} imports {target} ({graph[source][target].relative_to(SRC)})')
    return '\n'.join(lines)


def workspace_graph():
    return dependency_graph({package: SRC / package for package in PACKAGES
                             if (SRC / package / package).is_dir()}, PACKAGES)


def test_no_cycle_between_the_subpackages_or_top_level_modules():
    graph = workspace_graph()
    assert {'lls_sim.board', 'lls_sim.bridge', 'lls_sim.mujoco_model', 'lls_sim.basin',
            'lls_control.nodes'} <= set(graph)          # the walk found the subpackages
    cycle = find_cycle(graph)
    assert cycle is None, 'an import cycle:\n' + describe(cycle, graph)


def test_no_cycle_between_the_packages():
    packages = defaultdict(set)
    for unit, targets in workspace_graph().items():
        packages[unit.split('.')[0]] |= {target.split('.')[0] for target in targets} - {unit.split('.')[0]}
    assert packages['lls_sim'] >= {'lls_control', 'lls_board'}     # edges are there to find
    assert find_cycle(packages) is None, dict(packages)


def test_the_board_side_does_not_import_the_host_side():
    """What runs on (or as) the board speaks the protocol; the host's session, link and clock are in the bridge."""
    assert 'lls_sim.bridge' not in workspace_graph()['lls_sim.board']


def test_the_host_side_imports_nothing_of_the_sim():
    """The bridge (the host's core, session and link, the backends' interface) runs on the robot's
    computer: the MuJoCo robot's backend plugs into it from the sim side, with no import back; the
    protocol it speaks is the board's package's."""
    bridge = workspace_graph()['lls_sim.bridge']
    assert not {'lls_sim.mujoco_model', 'lls_sim.board', 'lls_sim.basin', 'lls_sim.rigid_body'} & set(bridge)
    assert 'lls_board.protocol' in bridge


@pytest.fixture
def tree_with_a_cycle(tmp_path):
    """A package ``pkg`` whose subpackage ``a`` imports ``b`` lazily and ``b`` imports ``a`` relatively."""
    package = tmp_path / 'pkg'
    for sub in ('a', 'b'):
        (package / sub).mkdir(parents=True)
        (package / sub / '__init__.py').write_text('')
    (package / '__init__.py').write_text('')
    (package / 'a' / 'core.py').write_text('def f():\n    from pkg.b.tools import g\n    return g\n')
    (package / 'b' / 'tools.py').write_text('from ..a import core\n\ndef g():\n    return core\n')
    (package / 'c.py').write_text('from pkg.a import core\n')
    return tmp_path


def test_the_reader_finds_a_cycle_through_a_lazy_and_a_relative_import(tree_with_a_cycle):
    graph = dependency_graph({'pkg': tree_with_a_cycle}, ['pkg'])
    assert dict(graph) == {'pkg': {}, 'pkg.a': {'pkg.b': tree_with_a_cycle / 'pkg/a/core.py'},
                           'pkg.b': {'pkg.a': tree_with_a_cycle / 'pkg/b/tools.py'},
                           'pkg.c': {'pkg.a': tree_with_a_cycle / 'pkg/c.py'}}
    assert sorted(find_cycle(graph)[:2]) == ['pkg.a', 'pkg.b']


def test_without_the_back_edge_there_is_no_cycle(tree_with_a_cycle):
    (tree_with_a_cycle / 'pkg' / 'b' / 'tools.py').write_text('def g():\n    return 1\n')
    assert find_cycle(dependency_graph({'pkg': tree_with_a_cycle}, ['pkg'])) is None
