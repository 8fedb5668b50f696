"""Each workspace package's package.xml declares exactly what its code uses.

For an ament_python package, every Python file is parsed with ``ast`` and the
top-level name of each absolute import is mapped to a rosdep key:

* the standard library (``sys.stdlib_module_names``) needs nothing;
* the package's own modules, and a test's sibling helper modules, need nothing;
* a name in ``IMPORT_TO_ROSDEP`` maps to that rosdep key (the keys as in
  rosdistro's ``rosdep/python.yaml``);
* any other name must be a ROS package: a sibling workspace package or a
  package in the ament index of the sourced environment (``rclpy``,
  ``sensor_msgs``, ...), whose key is its own name.

Files under ``test/`` are test code (``test_depend``, or an ``exec_depend``),
``setup.py`` is build code (``buildtool_depend``/``build_depend``), everything
else runs (``exec_depend``/``depend``). The test fails on an import with no
declared key and on a declared key that no code uses.

A test may also import a helper module of another workspace package's tests
(e.g. lls_board's ``board_strategies``): it needs that package. And it may import a
workspace package that itself depends on the tested one (a test of the two
together, e.g. lls_board's C codec against lls_sim's Python reference): that
one is *not* declared, since colcon orders packages by every kind of
dependency, test ones included, and could not order the cycle.

An interface package (``ament_cmake``, a member of ``rosidl_interface_packages``
or with ``.msg``/``.srv``/``.action`` files) is checked against its interfaces and
``CMakeLists.txt``: every package whose types the interfaces use is a
``<depend>``, listed in ``rosidl_generate_interfaces(... DEPENDENCIES ...)`` and
``find_package``'d; every build dependency is ``find_package``'d.

Any other ``ament_cmake`` package is C built by CMake with a Python package
installed beside it (``ament_cmake_python``; lls_board, lls_plant): its Python
code is checked by the Python rules above (run-time and test code; there is no
``setup.py``), its ``CMakeLists.txt`` by the CMake one: every buildtool
dependency is ``find_package``'d and every ``find_package`` is declared (a
buildtool dependency, or a ``<depend>``/``build_depend`` for a library; CMake's
own Find modules need nothing). A ``<depend>`` (built against, needed at run
time: a library the C links) need not be imported by the Python code.

A new third-party import needs one line in ``IMPORT_TO_ROSDEP`` (look the key
up in rosdistro's ``rosdep/python.yaml``) and one in the package.xml.
"""
from __future__ import annotations

import ast
import os
import re
import subprocess
import sys
from pathlib import Path

import pytest
from catkin_pkg.package import parse_package

REPO_ROOT = Path(__file__).resolve().parent.parent
SRC = REPO_ROOT / 'ros2_ws' / 'src'

# Python import name -> rosdep key. Keys checked against ros/rosdistro
# rosdep/python.yaml (2026-08). None: no rosdep key exists; the reason says
# what installs it instead (only allowed in test code).
IMPORT_TO_ROSDEP = {
    'numpy': 'python3-numpy',
    'scipy': 'python3-scipy',
    'yaml': 'python3-yaml',
    'serial': 'python3-serial',
    'matplotlib': 'python3-matplotlib',
    'numba': 'python3-numba',
    'imageio': 'python3-imageio',
    'PIL': 'python3-pil',
    'tqdm': 'python3-tqdm',
    'hypothesis': 'python3-hypothesis',
    'pytest': 'python3-pytest',
    'setuptools': 'python3-setuptools',
    'mujoco': 'python3-mujoco-pip',
    'cobs': 'python-cobs-pip',
    # rosdistro has no key for the `mcap` pip package alone; the pip package
    # behind mcap-ros2-support requires it.
    'mcap': 'mcap-ros2-support',
    'mcap_ros2': 'mcap-ros2-support',
}
NO_ROSDEP_KEY = {
    'crc': 'pip package crc (pinned in requirements-python.txt): no rosdep key in rosdistro',
}
#: Optional features of run-time code: imported only when the user asks for them (and then with a
#: clear error if missing), installed by requirements-python.txt, and no rosdep key to declare.
OPTIONAL_RUNTIME_IMPORTS = {
    'distributed': 'Dask distributed, for sweeps on a cluster (--scheduler): no rosdep key in rosdistro',
    'foxglove': 'pip foxglove-sdk, for the foxglove_bridge node only (lls_sim.live_view): no rosdep key in '
                'rosdistro (checked 2026-08)',
}

#: ROS packages that run-time code imports (their rosdep key is their name) but that the PyPI route's
#: ament index lacks: the launch file is for apt Jazzy users, whose ROS has them.
ROS_PACKAGES_NOT_ON_PYPI = {
    'launch': 'ros2/launch, imported by lls_sim/launch/lls_stack.launch.py',
    'launch_ros': 'ros2/launch_ros, imported by lls_sim/launch/lls_stack.launch.py',
}

#: find_package() names that are CMake's own Find modules (no package to declare).
CMAKE_FIND_MODULES = {
    'Python3': "CMake's FindPython3 (the interpreter a CMakeLists.txt asks for a wheel's path)",
    'Threads': "CMake's FindThreads",
    'PkgConfig': "CMake's FindPkgConfig",
}

PYTHON_EXEC_TAGS = ('exec_depends',)          # <depend> counts as exec too
PYTHON_TEST_TAGS = ('test_depends', 'exec_depends')
PYTHON_BUILD_TAGS = ('buildtool_depends', 'build_depends')


def workspace_packages():
    """{name: (directory, catkin_pkg Package)} of every package under ros2_ws/src."""
    found = {}
    for manifest in sorted(SRC.glob('*/package.xml')):
        package = parse_package(str(manifest))
        found[package.name] = (manifest.parent, package)
    return found


WORKSPACE = workspace_packages()

NON_TEST_TAGS = ('build_depends', 'buildtool_depends', 'build_export_depends', 'buildtool_export_depends',
                 'exec_depends')


def workspace_test_helpers(workspace):
    """{module: package} of the helper modules in each package's test/ (not test files, not conftest)."""
    helpers = {}
    for name, (package_dir, _) in workspace.items():
        for path in sorted((package_dir / 'test').glob('*.py')):
            if not path.stem.startswith('test_') and path.stem != 'conftest':
                helpers.setdefault(path.stem, name)
    return helpers


def dependents(name, workspace):
    """The workspace packages that depend on ``name`` by any kind but test, directly or through others."""
    deps = {other: names(package, NON_TEST_TAGS) & set(workspace) for other, (_, package) in workspace.items()}
    found, frontier = set(), {name}
    while frontier:
        frontier = {other for other, d in deps.items() if d & frontier} - found - {name}
        found |= frontier
    return found


def ament_index_packages():
    """Names of the packages in the ament index of the sourced environment."""
    prefixes = os.environ.get('AMENT_PREFIX_PATH')
    if not prefixes:
        result = subprocess.run(
            ['bash', '-c', 'source scripts/env.sh >/dev/null 2>&1; printf %s "$AMENT_PREFIX_PATH"'],
            cwd=REPO_ROOT, capture_output=True, text=True, stdin=subprocess.DEVNULL, timeout=60)
        prefixes = result.stdout
    names = set()
    for prefix in filter(None, prefixes.split(os.pathsep)):
        index = Path(prefix) / 'share' / 'ament_index' / 'resource_index' / 'packages'
        if index.is_dir():
            names.update(p.name for p in index.iterdir())
    if 'rclpy' not in names:
        pytest.fail('no ROS 2 in the ament index (AMENT_PREFIX_PATH): run scripts/setup.sh, '
                    'then source scripts/env.sh', pytrace=False)
    return names


def names(package, tags):
    return {dep.name for tag in tags for dep in getattr(package, tag)}


def imported_top_names(path):
    """Top-level names of the absolute imports anywhere in a Python file."""
    tree = ast.parse(path.read_text(), filename=str(path))
    found = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            found.update(alias.name.split('.')[0] for alias in node.names)
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            found.add(node.module.split('.')[0])
    return found


def own_modules(package_dir):
    """Importable top-level names the package itself provides."""
    own = set()
    for child in package_dir.iterdir():
        if child.is_dir() and (child / '__init__.py').is_file():
            own.add(child.name)
    return own


def python_files(package_dir):
    for path in sorted(package_dir.rglob('*.py')):
        parts = path.relative_to(package_dir).parts
        if '__pycache__' in parts or any(p.startswith('.') for p in parts):
            continue
        yield path, parts


def kind_of(parts):
    if parts[0] == 'test':
        return 'test'
    if parts == ('setup.py',):
        return 'build'
    return 'exec'


def python_package_problems(name, package_dir, package, ros_packages, cmake=False, workspace=None):
    """Problems (one line each) between the imports and the package.xml of an ament_python package, or
    of the Python code of an ament_cmake one (``cmake``: CMake builds it; see cmake_package_problems)."""
    workspace = WORKSPACE if workspace is None else workspace
    own = own_modules(package_dir) | {name}
    helpers = workspace_test_helpers(workspace)
    cyclic = dependents(name, workspace)
    needed = {'exec': {}, 'test': {}, 'build': {}}   # kind -> {key: first file}
    problems = []
    for path, parts in python_files(package_dir):
        kind = kind_of(parts)
        siblings = {p.stem for p in path.parent.glob('*.py')} | {
            p.name for p in path.parent.iterdir() if (p / '__init__.py').is_file()}
        for top in sorted(imported_top_names(path)):
            where = '/'.join(parts)
            if top in sys.stdlib_module_names or top in own or top in siblings:
                continue
            if top in OPTIONAL_RUNTIME_IMPORTS:
                continue
            if top in NO_ROSDEP_KEY:
                if kind != 'test':
                    problems.append(f'{name}: {where} imports {top!r}, which has no rosdep key '
                                    f'({NO_ROSDEP_KEY[top]}); only test code may')
                continue
            if top in IMPORT_TO_ROSDEP:
                key = IMPORT_TO_ROSDEP[top]
            elif top in workspace or top in ros_packages:
                key = top
            elif kind == 'test' and top in helpers:
                key = helpers[top]                       # another package's test helper: that package
            else:
                problems.append(
                    f'{name}: {where} imports {top!r}, which is neither stdlib, the package '
                    "itself, a ROS package nor in IMPORT_TO_ROSDEP: add its rosdep key (rosdistro's "
                    'rosdep/python.yaml) to IMPORT_TO_ROSDEP in tests/test_package_deps.py and to package.xml')
                continue
            if key in cyclic:
                if kind != 'test':
                    problems.append(f'{name}: {where} imports {top!r}, which depends on {name}: run-time code '
                                    'cannot import a package built on this one (package.xml cannot declare the '
                                    f'cycle); move it to {key} or to a test')
                continue                                 # a test of the two together: not declared (a cycle)
            needed[kind].setdefault(key, where)

    allowed = {'exec': PYTHON_EXEC_TAGS, 'test': PYTHON_TEST_TAGS, 'build': PYTHON_BUILD_TAGS}
    tag_hint = {'exec': 'exec_depend', 'test': 'test_depend', 'build': 'buildtool_depend'}
    for kind, keys in needed.items():
        declared = names(package, allowed[kind])
        for key, where in sorted(keys.items()):
            if key not in declared:
                problems.append(f'{name}: {where} imports what <{tag_hint[kind]}>{key}</{tag_hint[kind]}> '
                                'provides, and package.xml does not declare it')
    # An ament_cmake package's <depend>s (a library its C links: built against, loaded at run time) need no
    # Python import; its build side is cmake_package_problems'.
    linked = names(package, ('build_depends',)) if cmake else set()
    unused = [(('exec_depends',), set(needed['exec']) | linked, 'run-time code'),
              (('test_depends',), set(needed['test']) | cyclic, 'test code')]   # cyclic: told below
    if not cmake:
        unused += [(('build_depends', 'buildtool_depends'), set(needed['build']), 'setup.py'),
                   (('build_export_depends',), set(), 'anything (an ament_python package exports nothing)')]
    for tags, kind_keys, what in unused:
        for key in sorted(names(package, tags) - kind_keys):
            problems.append(f'{name}: package.xml declares {key} ({"/".join(t[:-1] for t in tags)}), '
                            f'and no {what} imports it')
    for key in sorted(names(package, ('test_depends',)) & cyclic):
        problems.append(f'{name}: package.xml declares test_depend {key}, which depends on {name}: colcon '
                        'cannot order the cycle (a test of the two together declares neither)')
    return problems


def find_packages(package_dir):
    """The find_package() names of a CMakeLists.txt (comments left out)."""
    cmake = re.sub(r'#[^\n]*', '', (package_dir / 'CMakeLists.txt').read_text())
    return set(re.findall(r'find_package\(\s*([A-Za-z0-9_]+)', cmake))


def cmake_package_problems(name, package_dir, package):
    """Problems between the CMakeLists.txt and the package.xml of an ament_cmake package (not interfaces):
    every buildtool dependency is find_package()d, and every find_package() is declared."""
    found = find_packages(package_dir) - set(CMAKE_FIND_MODULES)
    buildtool, build = names(package, ('buildtool_depends',)), names(package, ('build_depends',))
    problems = [f'{name}: buildtool dependency {dep} is not find_package()d in CMakeLists.txt'
                for dep in sorted(buildtool - found)]
    problems += [f'{name}: CMakeLists.txt find_package({dep}) is not declared in package.xml '
                 '(<buildtool_depend>, or <depend> for a library)' for dep in sorted(found - buildtool - build)]
    return problems


def interface_package_problems(name, package_dir, package):
    """Problems between the interfaces, CMakeLists.txt and package.xml of an ament_cmake interface package."""
    problems = []
    used = set()
    for path in sorted(package_dir.glob('*/*.msg')) + sorted(package_dir.glob('*/*.srv')) + \
            sorted(package_dir.glob('*/*.action')):
        for line in path.read_text().splitlines():
            line = line.split('#', 1)[0].strip()
            if not line or line.startswith('---'):
                continue
            match = re.match(r'([A-Za-z_][A-Za-z0-9_]*)/[A-Za-z_][A-Za-z0-9_]*', line.split()[0])
            if match and match.group(1) != name:
                used.add(match.group(1))
    cmake = re.sub(r'#[^\n]*', '', (package_dir / 'CMakeLists.txt').read_text())
    found = set(re.findall(r'find_package\(\s*([A-Za-z0-9_]+)', cmake))
    generate = re.search(r'rosidl_generate_interfaces\((.*?)\)', cmake, re.S)
    generate_deps = set()
    if generate and 'DEPENDENCIES' in generate.group(1):
        tail = generate.group(1).split('DEPENDENCIES', 1)[1]
        generate_deps = set(re.findall(r'[A-Za-z0-9_]+', tail.split('ADD_LINTER_TESTS')[0]))

    build, exec_, export = (names(package, (t,)) for t in
                            ('build_depends', 'exec_depends', 'build_export_depends'))
    buildtool = names(package, ('buildtool_depends',))
    for dep in sorted(used):
        for label, have in (('<depend> (build)', build), ('<depend> (exec)', exec_),
                            ('<depend> (build_export)', export),
                            ('find_package in CMakeLists.txt', found),
                            ('rosidl_generate_interfaces DEPENDENCIES', generate_deps)):
            if dep not in have:
                problems.append(f'{name}: the interfaces use {dep} types; missing from {label}')
    for dep in sorted((build | export | generate_deps) - used):
        problems.append(f'{name}: {dep} is declared (build/build_export/DEPENDENCIES) and no interface uses it')
    for dep in sorted(exec_ - used - {'rosidl_default_runtime'}):
        problems.append(f'{name}: exec dependency {dep} is used by no interface')
    for dep in sorted(buildtool - found):
        problems.append(f'{name}: buildtool dependency {dep} is not find_package()d in CMakeLists.txt')
    for dep in sorted(found - buildtool - build):
        problems.append(f'{name}: CMakeLists.txt find_package({dep}) is not declared in package.xml')
    if 'rosidl_default_runtime' not in exec_:
        problems.append(f'{name}: an interface package needs <exec_depend>rosidl_default_runtime</exec_depend>')
    if 'rosidl_interface_packages' not in {g.name for g in package.member_of_groups}:
        problems.append(f'{name}: an interface package is <member_of_group>rosidl_interface_packages</member_of_group>')
    return problems


def build_type(package):
    types = [e.content for e in package.exports if e.tagname == 'build_type']
    return types[0] if types else None


def test_the_workspace_has_the_three_packages():
    assert {'lls_control', 'lls_sim', 'lls_msgs_py'} <= set(WORKSPACE)


@pytest.mark.parametrize('name', sorted(WORKSPACE))
def test_package_xml_is_format_3_and_valid(name):
    package_dir, package = WORKSPACE[name]
    assert package.package_format == 3, f'{name}: package.xml is format {package.package_format}'
    package.validate()   # catkin_pkg raises InvalidPackage on a malformed manifest
    assert build_type(package) in ('ament_python', 'ament_cmake'), build_type(package)


def is_interface_package(package_dir, package):
    return ('rosidl_interface_packages' in {g.name for g in package.member_of_groups}
            or any(any(package_dir.glob(f'*/*.{ext}')) for ext in ('msg', 'srv', 'action')))


def package_problems(name, package_dir, package, ros_packages, workspace=None):
    """Every problem of a package, by its kind (see the module's docstring)."""
    if build_type(package) == 'ament_python':
        return python_package_problems(name, package_dir, package, ros_packages, workspace=workspace)
    if is_interface_package(package_dir, package):
        return interface_package_problems(name, package_dir, package)
    return (python_package_problems(name, package_dir, package, ros_packages, cmake=True, workspace=workspace)
            + cmake_package_problems(name, package_dir, package))


@pytest.mark.parametrize('name', sorted(WORKSPACE))
def test_package_xml_declares_exactly_what_the_code_uses(name):
    package_dir, package = WORKSPACE[name]
    problems = package_problems(name, package_dir, package, ament_index_packages() | set(ROS_PACKAGES_NOT_ON_PYPI))
    assert not problems, '\n' + '\n'.join(problems)


# --- the checker itself must be able to fail ---------------------------------

def _fake_python_package(tmp_path, imports, exec_deps, test_deps=(), test_imports=()):
    pkg = tmp_path / 'fake_pkg'
    (pkg / 'fake_pkg').mkdir(parents=True)
    (pkg / 'fake_pkg' / '__init__.py').write_text('')
    (pkg / 'fake_pkg' / 'mod.py').write_text(
        'import os\nfrom . import sibling\nfrom fake_pkg import other\n'
        + ''.join(f'import {m}\n' for m in imports))
    (pkg / 'test').mkdir()
    (pkg / 'test' / 'helpers.py').write_text('')
    (pkg / 'test' / 'test_x.py').write_text(
        'import helpers\n' + ''.join(f'import {m}\n' for m in test_imports))
    (pkg / 'setup.py').write_text('from setuptools import setup\n')
    deps = ''.join(f'<exec_depend>{d}</exec_depend>' for d in exec_deps)
    deps += ''.join(f'<test_depend>{d}</test_depend>' for d in test_deps)
    (pkg / 'package.xml').write_text(
        '<?xml version="1.0"?><package format="3"><name>fake_pkg</name><version>0.0.0</version>'
        '<description>d</description><maintainer email="m@example.com">m</maintainer><license>MIT</license>'
        f'<buildtool_depend>python3-setuptools</buildtool_depend>{deps}'
        '<export><build_type>ament_python</build_type></export></package>')
    return pkg, parse_package(str(pkg / 'package.xml'))


def test_checker_reports_a_missing_and_an_unused_dependency(tmp_path):
    pkg, package = _fake_python_package(tmp_path, ['numpy', 'rclpy'], ['rclpy', 'python3-scipy'],
                                        test_imports=['hypothesis'])
    problems = python_package_problems('fake_pkg', pkg, package, {'rclpy'})
    text = '\n'.join(problems)
    assert len(problems) == 3, text
    assert 'fake_pkg/mod.py imports what <exec_depend>python3-numpy</exec_depend>' in text
    assert 'declares python3-scipy' in text
    assert 'test/test_x.py imports what <test_depend>python3-hypothesis</test_depend>' in text


def test_checker_reports_an_unknown_import(tmp_path):
    pkg, package = _fake_python_package(tmp_path, ['some_new_lib'], [])
    problems = python_package_problems('fake_pkg', pkg, package, {'rclpy'})
    assert len(problems) == 1 and "'some_new_lib'" in problems[0] and 'IMPORT_TO_ROSDEP' in problems[0]


def test_checker_accepts_a_complete_package(tmp_path):
    pkg, package = _fake_python_package(tmp_path, ['numpy', 'yaml', 'sensor_msgs'],
                                        ['python3-numpy', 'python3-yaml', 'sensor_msgs'],
                                        test_deps=['python3-pytest'], test_imports=['pytest', 'numpy'])
    assert python_package_problems('fake_pkg', pkg, package, {'sensor_msgs'}) == []


def test_checker_of_interfaces_reports_a_missing_and_an_unused_dependency(tmp_path):
    pkg = tmp_path / 'fake_msgs'
    (pkg / 'msg').mkdir(parents=True)
    (pkg / 'msg' / 'A.msg').write_text('# comment std_msgs/Nothing\nstd_msgs/Header header\n'
                                       'geometry_msgs/Vector3 v\nfake_msgs/B b\nuint8 X=1\n')
    (pkg / 'CMakeLists.txt').write_text(
        'find_package(ament_cmake REQUIRED)\nfind_package(rosidl_default_generators REQUIRED)\n'
        'find_package(std_msgs REQUIRED)\n'
        'rosidl_generate_interfaces(${PROJECT_NAME} "msg/A.msg" DEPENDENCIES std_msgs)\n')
    (pkg / 'package.xml').write_text(
        '<?xml version="1.0"?><package format="3"><name>fake_msgs</name><version>0.0.0</version>'
        '<description>d</description><maintainer email="m@example.com">m</maintainer><license>MIT</license>'
        '<buildtool_depend>ament_cmake</buildtool_depend>'
        '<buildtool_depend>rosidl_default_generators</buildtool_depend>'
        '<depend>std_msgs</depend><depend>builtin_interfaces</depend>'
        '<exec_depend>rosidl_default_runtime</exec_depend>'
        '<member_of_group>rosidl_interface_packages</member_of_group>'
        '<export><build_type>ament_cmake</build_type></export></package>')
    problems = interface_package_problems('fake_msgs', pkg, parse_package(str(pkg / 'package.xml')))
    text = '\n'.join(problems)
    assert 'the interfaces use geometry_msgs types; missing from <depend> (build)' in text
    assert 'geometry_msgs types; missing from rosidl_generate_interfaces DEPENDENCIES' in text
    assert 'builtin_interfaces is declared' in text
    assert 'fake_msgs types' not in text and 'Nothing' not in text


def _fake_cmake_python_package(tmp_path, find, buildtool, deps, imports=(), test_imports=(), helper=False):
    """An ament_cmake package with a Python package (ament_cmake_python): ``find``: CMake's find_package()s;
    ``deps``: package.xml lines as (tag, key)."""
    pkg = tmp_path / 'fake_board'
    (pkg / 'fake_board').mkdir(parents=True)
    (pkg / 'src').mkdir()
    (pkg / 'src' / 'servo.c').write_text('int x;\n')
    (pkg / 'fake_board' / '__init__.py').write_text('')
    (pkg / 'fake_board' / 'binding.py').write_text(
        'import ctypes\nfrom . import sibling\n' + ''.join(f'import {m}\n' for m in imports))
    (pkg / 'test').mkdir()
    (pkg / 'test' / 'rig.py').write_text('import fake_board\n')
    (pkg / 'test' / 'test_servo.py').write_text(
        'import rig\nimport fake_board.binding\n' + ''.join(f'import {m}\n' for m in test_imports))
    (pkg / 'CMakeLists.txt').write_text(
        'cmake_minimum_required(VERSION 3.16)\nproject(fake_board C)\n# find_package(commented_out REQUIRED)\n'
        + ''.join(f'find_package({f} REQUIRED)\n' for f in find)
        + 'add_library(fake SHARED src/servo.c)\nament_python_install_package(${PROJECT_NAME})\nament_package()\n')
    lines = ''.join(f'<buildtool_depend>{d}</buildtool_depend>' for d in buildtool)
    lines += ''.join(f'<{tag}>{key}</{tag}>' for tag, key in deps)
    (pkg / 'package.xml').write_text(
        '<?xml version="1.0"?><package format="3"><name>fake_board</name><version>0.0.0</version>'
        '<description>d</description><maintainer email="m@example.com">m</maintainer><license>MIT</license>'
        f'{lines}<export><build_type>ament_cmake</build_type></export></package>')
    package = parse_package(str(pkg / 'package.xml'))
    workspace = {'fake_board': (pkg, package)}
    if helper:                                   # a package built on fake_board, with a test helper module
        other = tmp_path / 'fake_sim'
        (other / 'test').mkdir(parents=True)
        (other / 'test' / 'sim_strategies.py').write_text('')
        (other / 'package.xml').write_text(
            '<?xml version="1.0"?><package format="3"><name>fake_sim</name><version>0.0.0</version>'
            '<description>d</description><maintainer email="m@example.com">m</maintainer><license>MIT</license>'
            '<exec_depend>fake_board</exec_depend><export><build_type>ament_python</build_type></export></package>')
        workspace['fake_sim'] = (other, parse_package(str(other / 'package.xml')))
    return pkg, package, workspace


def _mixed_problems(pkg, package, workspace, ros_packages=('ament_index_python', 'lls_tool')):
    assert not is_interface_package(pkg, package)
    return package_problems('fake_board', pkg, package, set(ros_packages), workspace=workspace)


def test_checker_of_a_cmake_package_with_python_reports_each_side(tmp_path):
    pkg, package, workspace = _fake_cmake_python_package(
        tmp_path, find=['ament_cmake', 'ament_cmake_python', 'lls_tool', 'Python3'],
        buildtool=['ament_cmake', 'ament_cmake_cppcheck'],
        deps=[('exec_depend', 'ament_index_python'), ('exec_depend', 'python3-scipy'),
              ('test_depend', 'python3-pytest'), ('test_depend', 'python3-yaml')],
        imports=['numpy', 'ament_index_python'], test_imports=['pytest', 'hypothesis'])
    problems = _mixed_problems(pkg, package, workspace)
    text = '\n'.join(problems)
    assert sorted(problems) == sorted([
        'fake_board: fake_board/binding.py imports what <exec_depend>python3-numpy</exec_depend> provides, '
        'and package.xml does not declare it',
        'fake_board: test/test_servo.py imports what <test_depend>python3-hypothesis</test_depend> provides, '
        'and package.xml does not declare it',
        'fake_board: package.xml declares python3-scipy (exec_depend), and no run-time code imports it',
        'fake_board: package.xml declares python3-yaml (test_depend), and no test code imports it',
        'fake_board: buildtool dependency ament_cmake_cppcheck is not find_package()d in CMakeLists.txt',
        'fake_board: CMakeLists.txt find_package(ament_cmake_python) is not declared in package.xml '
        '(<buildtool_depend>, or <depend> for a library)',
        'fake_board: CMakeLists.txt find_package(lls_tool) is not declared in package.xml '
        '(<buildtool_depend>, or <depend> for a library)']), text
    assert 'commented_out' not in text and 'Python3' not in text and 'setup.py' not in text


def test_checker_accepts_a_complete_cmake_package_with_python(tmp_path):
    """A linked <depend> the Python does not import, a Find module, a sibling test helper, and a test that
    imports a package built on this one (and its test helper), undeclared."""
    pkg, package, workspace = _fake_cmake_python_package(
        tmp_path, find=['ament_cmake', 'ament_cmake_python', 'lls_tool', 'Python3'],
        buildtool=['ament_cmake', 'ament_cmake_python'],
        deps=[('depend', 'lls_tool'), ('exec_depend', 'ament_index_python'), ('exec_depend', 'python3-numpy'),
              ('test_depend', 'python3-pytest')],
        imports=['numpy', 'ament_index_python'], test_imports=['pytest', 'numpy', 'fake_sim', 'sim_strategies'],
        helper=True)
    assert _mixed_problems(pkg, package, workspace) == []


def test_checker_refuses_a_test_dependency_that_makes_a_cycle(tmp_path):
    pkg, package, workspace = _fake_cmake_python_package(
        tmp_path, find=['ament_cmake', 'ament_cmake_python'], buildtool=['ament_cmake', 'ament_cmake_python'],
        deps=[('test_depend', 'fake_sim'), ('test_depend', 'python3-pytest')],
        test_imports=['pytest', 'sim_strategies'], helper=True)
    problems = _mixed_problems(pkg, package, workspace)
    assert problems == ['fake_board: package.xml declares test_depend fake_sim, which depends on fake_board: '
                        'colcon cannot order the cycle (a test of the two together declares neither)'], problems


def test_checker_refuses_run_time_code_that_imports_a_package_built_on_it(tmp_path):
    pkg, package, workspace = _fake_cmake_python_package(
        tmp_path, find=['ament_cmake', 'ament_cmake_python'], buildtool=['ament_cmake', 'ament_cmake_python'],
        deps=[], imports=['fake_sim'], helper=True)
    assert _mixed_problems(pkg, package, workspace) == [
        "fake_board: fake_board/binding.py imports 'fake_sim', which depends on fake_board: run-time code cannot "
        'import a package built on this one (package.xml cannot declare the cycle); move it to fake_sim or to a test']


def test_checker_maps_a_test_helper_of_another_package_to_that_package(tmp_path):
    pkg, package, workspace = _fake_cmake_python_package(
        tmp_path, find=['ament_cmake', 'ament_cmake_python'], buildtool=['ament_cmake', 'ament_cmake_python'],
        deps=[('test_depend', 'python3-pytest')], test_imports=['pytest', 'sim_strategies'], helper=True)
    # fake_sim no longer depends on fake_board: its helper is an ordinary test dependency
    sim_dir, _ = workspace['fake_sim']
    (sim_dir / 'package.xml').write_text((sim_dir / 'package.xml').read_text().replace(
        '<exec_depend>fake_board</exec_depend>', ''))
    workspace['fake_sim'] = (sim_dir, parse_package(str(sim_dir / 'package.xml')))
    assert _mixed_problems(pkg, package, workspace) == [
        'fake_board: test/test_servo.py imports what <test_depend>fake_sim</test_depend> provides, and '
        'package.xml does not declare it']
