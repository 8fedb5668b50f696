"""Every benchmark script runs: each in its ``--smoke`` mode, which prints its figures and its bars.

A benchmark nobody runs rots (``bench_rigid_body.py`` crashed for weeks on a
renamed method). Here each script in ``benchmarks/`` with a ``__main__`` runs
in a subprocess, as a user runs it, with a smoke run short enough for the
suite; the test checks that it exits 0 and prints the lines of its figures,
never a figure's value or a timing (the figures of a smoke run mean nothing).
The helper modules (no ``__main__``) are imported by the scripts.
"""
import re
import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parent.parent
BENCHMARKS = REPO / 'benchmarks'

#: script -> (its extra arguments, the lines its smoke run must print)
SMOKE = {
    'bench_basin.py': ((), (r'basin Monte Carlo: \d+ trials .* of the bar', r'raw mj_step before / after')),
    'bench_bridge_core.py': ((), (r'standalone .* ms per robot s, bridge core', r'median ratio \(bridge core')),
    'bench_firmware.py': ((), (r'level_1\.0: \d+ periods', r'servo period \(sense \+ command, both legs\)',
                              r'worst servo period over 1 vector')),
    'bench_graph.py': ((), (r'raw mujoco\.mj_step on the robot\'s model', r'standalone closed loop .*\(bar >= 0\.7\)',
                            r'lockstep, .*\(bar >= 0\.5\)', r'realtime, one process per node.*\(bar >= 99\.9 %\)')),
    'bench_hil.py': ((), (r'reference.*: \d+ strides at', r'run 1: (pass|FAIL): ', r'passed \d of 1')),
    'bench_mujoco.py': ((), (r'physics  \(mj_step x\d/period\)', r'closed loop \(controllers at 1 kHz\)',
                             r'bar: the closed loop at >= 0\.7 of raw mj_step')),
    'bench_pil.py': ((), (r'reference.*: \d+ strides at', r'time scale 1, run 1: (pass|FAIL): ',
                          r'time scale 1: passed \d of 1')),
    'bench_rclpy_floor.py': (('--rt-priority', 'off'), (r'rclpy floor, ', r'CPU per tick: bridge process')),
    'bench_rigid_body.py': ((), (r'return map, project \(numba', r'fixed points agree to',
                                 r'bar: the two fixed points agree to < 1e-8')),
    'bench_serial.py': ((), (r'clean link, physics', r'1 % of the bytes damaged both ways',
                             r'motors unplugged', r'  link: \d+ board frames per board second')),
    'fuzz_firmware.py': (('--decoder', '1000', '--plans', '1000', '--encoder', '1000', '--board', '200'), (r'==> corpus: \d+ files, exit 0', r'==> \d+ random cases in all')),
    'fuzz_protocol_v2.py': ((), (r'random_bytes: \d+ cases', r'FUZZ v2 total \d+ cases')),
    'soak_hil.py': ((), (r'robot time .* strides at', r'unhandled exceptions: ', r'RSS growth: .*\(bar < 5 MB each')),
    'wakeup_floor.py': (('--priority', '0'), (r'1 ms periods with no work, .*% of \d+ on time',)),
}


def scripts():
    return sorted(p.name for p in BENCHMARKS.glob('*.py') if "__name__ == '__main__'" in p.read_text()
                  or '__name__ == "__main__"' in p.read_text())


def test_every_benchmark_script_has_a_smoke_run_here():
    assert scripts() == sorted(SMOKE)
    for name in scripts():
        assert '--smoke' in (BENCHMARKS / name).read_text(), f'{name} has no --smoke mode'


def test_the_helpers_are_what_scripts_import():
    helpers = sorted(p.stem for p in BENCHMARKS.glob('*.py') if p.name not in SMOKE)
    sources = '\n'.join((BENCHMARKS / name).read_text() for name in SMOKE)
    for helper in helpers:
        assert re.search(rf'^(from|import) {helper}\b', sources, re.M), f'benchmarks/{helper}.py is used by no script'


@pytest.mark.parametrize('script', sorted(SMOKE))
def test_the_benchmark_runs_in_its_smoke_mode(script, ros_env, tmp_path):
    extra, lines = SMOKE[script]
    args = [sys.executable, str(BENCHMARKS / script), '--smoke', *extra]
    if script == 'bench_basin.py':
        args += ['--out', str(tmp_path / 'basin')]
    proc = subprocess.run(args, cwd=REPO, env=ros_env, stdin=subprocess.DEVNULL, capture_output=True, text=True,
                          timeout=600)
    shown = f'\n--- stdout\n{proc.stdout[-4000:]}\n--- stderr\n{proc.stderr[-4000:]}'
    assert proc.returncode == 0, f'{script} --smoke exited {proc.returncode}{shown}'
    for line in lines:
        assert re.search(line, proc.stdout), f'{script} --smoke printed no line matching {line!r}{shown}'
