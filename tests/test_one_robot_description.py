"""The robot's dimensions are written once: in lls_description's robot.yaml (issue 31's bar).

Every source, config and script of the workspace outside the tests is read; a leg length or a hip
offset given a number (``rest_length: 0.14``, ``l_dev = 0.015``, ``crank_length:=0.03``) anywhere
but robot.yaml is a second source of the robot's geometry.
"""
import re
import subprocess
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
DESCRIPTION = 'ros2_ws/src/lls_description/lls_description/robot.yaml'
GEOMETRY_NAMES = r'(rest_length|crank_length|rod_length|hip_lateral|hip_fore_aft|l0|l_dev|d1|d2|lateral|fore_aft)'
# a name (not part of a longer one; a quoted dict key has its quote before the colon), then ':' / '=' / ':=' (a YAML key, a
# field default, a keyword, a ROS argument), then a non-zero number (not a format spec like ':.3f')
GEOMETRY_LITERAL = re.compile(r'(?<![\w.])' + GEOMETRY_NAMES
                              + r'''\s*(?::=|:|=)\s*(?:float\s*=\s*)?-?(?!0?\.0+(?![\d]))\d*\.\d+(?![\w.])''')
# ParamSpec('rest_length', 0.14, ...): a node parameter with a length of its own
PARAMETER_LITERAL = re.compile(r"ParamSpec\('" + GEOMETRY_NAMES + r"',\s*-?\d*\.\d+")
#: Lines that give a length that is not the robot's, and why.
NOT_THE_ROBOT = ('cockroach',)      # rigid_body/params.py: the cockroach's COP of the paper's Fig. 4


def tracked_files():
    out = subprocess.run(['git', 'ls-files'], cwd=ROOT, capture_output=True, text=True, check=True).stdout
    return [path for path in out.split()
            if path.endswith(('.py', '.yaml', '.sh', '.c', '.h'))
            and '/test/' not in path and not path.startswith(('tests/', 'benchmarks/'))]


def test_the_geometry_pattern_finds_what_it_should():
    for text in ('    rest_length: 0.14', '    l_dev: float = 0.015', '"crank_length:=0.03"', 'hip_lateral=0.06',
                 '    lateral: 0.06', 'LLSParams(d2=-0.04)'):
        assert GEOMETRY_LITERAL.search(text), text
    assert PARAMETER_LITERAL.search("ParamSpec('rod_length', 0.05, 'the rod')")
    for text in ('    rest_length: float = field(default_factory=...)', 'envelope_lateral: float = 0.40',
                 'MAX_SIZE = {"lateral": 0.6}', 'f"{x * crank_length:.3f} N m"', 'l_dev=0.0'):
        assert not GEOMETRY_LITERAL.search(text), text


def test_the_leg_geometry_is_written_in_robot_yaml_only():
    found = {}
    for path in tracked_files():
        text = (ROOT / path).read_text(errors='replace')
        for number, line in enumerate(text.splitlines(), 1):
            if line.lstrip().startswith('#') or any(word in line for word in NOT_THE_ROBOT):
                continue
            if GEOMETRY_LITERAL.search(line) or PARAMETER_LITERAL.search(line):
                found.setdefault(path, []).append(f'{number}: {line.strip()}')
    assert set(found) == {DESCRIPTION}, {path: lines for path, lines in found.items() if path != DESCRIPTION}
