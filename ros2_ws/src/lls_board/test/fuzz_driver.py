"""The firmware's fuzz driver (firmware/test/fuzz/fuzz_firmware.c): build it, run it, read what it prints.

Shared by test_fuzz_firmware.py (the suite: the corpus and 10^4 cases per target) and
benchmarks/fuzz_firmware.py (>= 10^6 cases). The driver is a host program built with gcc's
AddressSanitizer and UBSan over its own copy of the firmware sources it fuzzes; see the
comment at the top of fuzz_firmware.c for its targets and checks.

Plan records (``--emit-plans``): each plan case as 108 bytes, little-endian: kind u8 (0
stance, 1 swing), side u8, step_index i64, current step i64, 11 f64 fields (a swing plan's 5,
then zeros), the C validator's verdict u8, the driver's rules' verdict u8 (lls_plan_result
codes). :func:`model_mismatches` holds them against lls_control.leg_plans.plan_problem.
"""
from __future__ import annotations

import os
import re
import shutil
import struct
import subprocess
import tempfile
from dataclasses import dataclass, field
from pathlib import Path
from typing import Dict, Iterator, List, Optional, Tuple

FIRMWARE = Path(__file__).resolve().parents[1] / 'firmware'
SOURCE = FIRMWARE / 'test' / 'fuzz'
CORPUS = SOURCE / 'corpus'
EXECUTABLE = 'fuzz_firmware'
SANITIZE_FLAGS = ['-fsanitize=address,undefined,float-cast-overflow', '-fno-sanitize-recover=all']

RECORD = struct.Struct('<BBqq11dBB')
assert RECORD.size == 108
LOADED, REPEATED = 0, 1
RESULT_NAMES = ('LOADED', 'REPEATED', 'NOT_FINITE', 'BAD_SIDE', 'OMEGA_RANGE', 'PHASE_RANGE', 'ANGLE_RANGE',
                'GAIN_RANGE', 'FRACTION_RANGE', 'STEP_PAST', 'YAW_RANGE')
CAUSES = ('cobs', 'short', 'crc', 'version', 'type', 'length', 'oversize')


def toolchain_problem() -> Optional[str]:
    """None if cmake and a C compiler with the ASan and UBSan runtimes are here, else what is missing."""
    if shutil.which('cmake') is None:
        return 'cmake not found (apt-get install -y cmake)'
    cc = shutil.which(os.environ['CC']) if os.environ.get('CC') else (shutil.which('cc') or shutil.which('gcc'))
    if cc is None:
        return f'no C compiler ({os.environ.get("CC") or "cc / gcc"}) found (apt-get install -y gcc)'
    with tempfile.TemporaryDirectory() as tmp:
        src = Path(tmp) / 'probe.c'
        src.write_text('int main(void) { return 0; }\n')
        proc = subprocess.run([cc, *SANITIZE_FLAGS, str(src), '-o', str(Path(tmp) / 'probe')],
                              capture_output=True, text=True, timeout=120)
        if proc.returncode != 0:
            return (f'{cc} cannot link -fsanitize=address,undefined (libasan / libubsan missing?): '
                    f'{proc.stderr.strip()[:300]}')
    return None


def build(build_dir: Path, firmware_dir: Optional[Path] = None, sanitize: bool = True, jobs: int = 2,
          timeout: float = 900.0) -> Path:
    """Configure (once) and build the driver in build_dir; returns the executable."""
    build_dir = Path(build_dir)
    args = ['cmake', '-S', str(SOURCE), '-B', str(build_dir), f'-DLLS_FUZZ_SANITIZE={"ON" if sanitize else "OFF"}']
    if firmware_dir is not None:
        args.append(f'-DLLS_FW_DIR={firmware_dir}')
    if not (build_dir / 'CMakeCache.txt').is_file() and shutil.which('ninja'):
        args += ['-G', 'Ninja']
    for cmd in (args, ['cmake', '--build', str(build_dir), '--parallel', str(jobs)]):
        proc = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout, stdin=subprocess.DEVNULL)
        if proc.returncode != 0:
            raise RuntimeError(f'{" ".join(cmd)} failed:\n{proc.stdout[-4000:]}\n{proc.stderr[-4000:]}')
    exe = build_dir / EXECUTABLE
    if not exe.is_file():
        raise RuntimeError(f'the build made no {exe}')
    return exe


@dataclass
class Summary:
    """The driver's printed counts."""

    text: str
    cases: Dict[str, int] = field(default_factory=dict)        # target -> cases run
    seconds: Dict[str, float] = field(default_factory=dict)    # target -> time it printed
    corpus_files: Optional[int] = None
    failures: Optional[int] = None
    verdicts: Dict[str, int] = field(default_factory=dict)     # plans: result name -> count
    causes: Dict[str, int] = field(default_factory=dict)       # decoder: bad-frame cause -> count (+ 'valid')
    board: Dict[str, int] = field(default_factory=dict)        # board: a few counts
    known: Dict[str, int] = field(default_factory=dict)        # known deviations -> count


def parse_summary(text: str) -> Summary:
    s = Summary(text)
    for line in text.splitlines():
        m = re.match(r'^(decoder|plans|encoder|board): (\d+) cases', line)
        if m:
            s.cases[m.group(1)] = int(m.group(2))
            t = re.search(r'; ([0-9.]+) s$', line)
            if t:
                s.seconds[m.group(1)] = float(t.group(1))
        if line.startswith('decoder:'):
            s.causes['valid'] = int(re.search(r'(\d+) valid', line).group(1))
            for cause in CAUSES:
                s.causes[cause] = int(re.search(rf'\b{cause} (\d+)', line).group(1))
        if line.startswith('plans:'):
            for name in RESULT_NAMES:
                found = re.search(rf'\b{name} (\d+)', line)
                if found:
                    s.verdicts[name] = int(found.group(1))
        if line.startswith('board:') and 'cases' in line:
            for key, pattern in (('armed_periods', r'\((\d+) armed'), ('servo_periods', r'(\d+) with the servo'),
                                 ('plan_frames', r'\((\d+) plans\)'), ('acks', r'(\d+) PLAN_ACKs'),
                                 ('acks_loaded', r'\((\d+) LOADED\)'), ('reboots', r'(\d+) reboots')):
                s.board[key] = int(re.search(pattern, line).group(1))
        m = re.match(r'^corpus: (\d+) files', line)
        if m:
            s.corpus_files = int(m.group(1))
        m = re.match(r'^failures: (\d+)$', line)
        if m:
            s.failures = int(m.group(1))
        if line.startswith('known deviations:'):
            for name, count in re.findall(r' ([^:;]+?) (\d+);', line.split(':', 1)[1]):
                s.known[name.strip()] = int(count)
    return s


@dataclass
class Run:
    returncode: int
    stdout: str
    stderr: str
    summary: Summary


def run(exe: Path, *args: str, timeout: float = 1800.0, cwd: Optional[Path] = None) -> Run:
    """Run the driver; its summary is on stdout (on stderr with --emit-plans -, not used here)."""
    proc = subprocess.run([str(exe), *args], capture_output=True, text=True, timeout=timeout,
                          stdin=subprocess.DEVNULL, cwd=cwd)
    return Run(proc.returncode, proc.stdout, proc.stderr, parse_summary(proc.stdout))


def run_emitting_plans(exe: Path, *args: str, timeout: float = 1800.0) -> Tuple[Run, bytes]:
    """Run the driver with --emit-plans - (records on stdout, the summary on stderr)."""
    proc = subprocess.run([str(exe), '--emit-plans', '-', *args], capture_output=True, timeout=timeout,
                          stdin=subprocess.DEVNULL)
    err = proc.stderr.decode(errors='replace')
    return Run(proc.returncode, '', err, parse_summary(err)), proc.stdout


def records(data: bytes) -> Iterator[Tuple[int, int, int, int, Tuple[float, ...], int, int]]:
    """(kind, side, step, current, fields, c_result, rules_result) of each plan record."""
    if len(data) % RECORD.size:
        raise ValueError(f'{len(data)} bytes of plan records: not a multiple of {RECORD.size}')
    for kind, side, step, current, *rest in RECORD.iter_unpack(data):
        fields, (c_result, rules_result) = tuple(rest[:11]), rest[11:]
        yield kind, side, step, current, fields if kind == 0 else fields[:5], c_result, rules_result


def host_plan(kind: int, side: int, step: int, fields: Tuple[float, ...]):
    """The lls_control.leg_plans plan of a record (a side byte other than 0 / 1: a side name no leg has)."""
    from lls_control.leg_plans import StancePlan, SwingPlan
    name = {0: 'left', 1: 'right'}.get(side, f'side{side}')
    return StancePlan(name, step, *fields) if kind == 0 else SwingPlan(name, step, *fields)


def model_mismatches(data: bytes, binding: bool = False, limit: int = 10) -> Tuple[int, int, List[str], Dict[str, int]]:
    """Hold every record against plan_problem (and, with binding, the production library through
    lls_board.leg_servo.plan_check). Returns (records, mismatches, the first ones described, the
    model's verdict counts by name)."""
    from lls_board.leg_servo import REJECT_CODES, plan_check
    from lls_control.leg_plans import plan_problem
    codes = {reason: code for code, reason in REJECT_CODES.items()}
    count, mismatches, described, verdicts = 0, 0, [], {}
    for kind, side, step, current, fields, c_result, rules_result in records(data):
        count += 1
        plan = host_plan(kind, side, step, fields)
        problem = plan_problem(plan, current)
        model = LOADED if problem is None else codes[problem]
        verdicts[RESULT_NAMES[model]] = verdicts.get(RESULT_NAMES[model], 0) + 1
        lib = model
        if binding:
            found = plan_check(plan, current)
            lib = LOADED if found is None else codes[found]
        if model == c_result == rules_result == lib:
            continue
        mismatches += 1
        if len(described) < limit:
            what = ('ACCEPTED by the firmware, refused by the model' if c_result == LOADED != model
                    else 'the verdicts differ')
            described.append(f'{what}: {plan!r} at current step {current}: model {RESULT_NAMES[model]}, '
                             f'C {RESULT_NAMES[c_result]}, driver rules {RESULT_NAMES[rules_result]}'
                             + (f', binding {RESULT_NAMES[lib]}' if binding else ''))
    return count, mismatches, described, verdicts
