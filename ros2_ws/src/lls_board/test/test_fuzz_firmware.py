"""The firmware's fuzz driver (firmware/test/fuzz/fuzz_firmware.c) under AddressSanitizer and UBSan.

The driver is built here (gcc -fsanitize=address,undefined,float-cast-overflow
-fno-sanitize-recover=all over its own copy of the firmware sources) into a temporary directory.
It replays the corpus (firmware/test/fuzz/corpus) and runs 10^4 random cases of each target: the
frame decoder, the plan validator, the encoders and the board's receive path. Each case is checked
against rules written in the driver from docs/serial_protocol.md, and any failure or sanitizer
report makes the driver exit non-zero. benchmarks/fuzz_firmware.py runs the same with >= 10^6
cases.

Also here: the driver's plan cases (bounds, one ulp either side, NaN, inf, -0.0, denormals, step
indices about 2^32) held against the model, lls_control.leg_plans.plan_problem, and against the
production library through the binding (lls_board.leg_servo.plan_check). test_plan_check.py holds
the same differential with Hypothesis's plans. Finally a mutant firmware with two planted bugs shows
the driver catches each one: an accepted invalid plan, and a one-byte over-read (ASan).

Without cmake, a C compiler or the sanitizer runtimes the tests skip, unless the environment
variable CI is set: then they fail. No test asserts a wall-clock time (the timeouts only stop a
hung build or run).
"""
import os
import shutil
import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent))   # fuzz_driver.py, next to this file
import fuzz_driver as fd  # noqa: E402

CASES = 10_000
SEED = 20261223
TARGETS = ('decoder', 'plans', 'encoder', 'board')
#: What the driver knows about and waits on a firmware fix for (fuzz_firmware.c, `known`);
#: anything else it finds is a failure.
#: (The three it found are fixed: framing's body_length, the CONFIG times' range, PLAN_ACK's documented leg.)
KNOWN = set()


def _require_toolchain():
    problem = fd.toolchain_problem()
    if problem:
        if os.environ.get('CI'):
            pytest.fail(f'{problem} (CI is set: not skipping)')
        pytest.skip(problem)


@pytest.fixture(scope='module')
def driver(tmp_path_factory):
    _require_toolchain()
    return fd.build(tmp_path_factory.mktemp('fuzz_build'))


def _explain(run):
    return f'exit {run.returncode}\n--- stdout\n{run.stdout[-6000:]}\n--- stderr\n{run.stderr[-6000:]}'


def test_the_corpus_replays_without_a_failure(driver):
    files = [p for p in fd.CORPUS.iterdir() if p.is_file()]
    run = fd.run(driver, '--corpus', str(fd.CORPUS), timeout=600)
    assert run.returncode == 0 and run.summary.failures == 0, _explain(run)
    assert run.summary.corpus_files == len(files) >= 150
    assert all(run.summary.cases.get(t, 0) > 0 for t in TARGETS), run.summary.cases
    assert set(run.summary.known) <= KNOWN, run.summary.known


def test_random_cases_of_every_target(driver):
    run = fd.run(driver, '--seed', str(SEED), *(arg for t in TARGETS for arg in (f'--{t}', str(CASES))),
                 timeout=1200)
    assert run.returncode == 0 and run.summary.failures == 0, _explain(run)
    assert run.summary.cases == {t: CASES for t in TARGETS}, run.summary.cases
    assert set(run.summary.known) <= KNOWN, run.summary.known
    # Nothing vacuous: valid frames and every bad-frame cause, every verdict but REPEATED (which
    # only a leg holding the plan gives), boards armed, running the servo, acknowledging plans.
    assert all(run.summary.causes[c] > 0 for c in ('valid', *fd.CAUSES)), run.summary.causes
    assert set(run.summary.verdicts) == set(fd.RESULT_NAMES) - {'REPEATED'}, run.summary.verdicts
    assert all(v > 0 for v in run.summary.verdicts.values()), run.summary.verdicts
    board = run.summary.board
    assert board['servo_periods'] > 0 and board['acks_loaded'] > 0 and board['reboots'] > 0, board


def test_the_drivers_plans_get_the_models_verdict(driver):
    run, data = fd.run_emitting_plans(driver, '--seed', str(SEED + 1), '--plans', str(CASES), timeout=600)
    assert run.returncode == 0 and run.summary.failures == 0, _explain(run)
    count, mismatches, described, verdicts = fd.model_mismatches(data, binding=True)
    assert count == CASES
    assert mismatches == 0, '\n'.join(described)
    assert set(verdicts) == set(fd.RESULT_NAMES) - {'REPEATED'}, verdicts


# Two planted bugs, one per property: a plan with omega 0 accepted (plan.c), a COBS block read one
# byte past the chunk (cobs.c).
MUTANTS = {
    'plan.c': ('if (!(plan->omega > 0.0 && plan->omega <= LLS_OMEGA_MAX)) {',
               'if (!(plan->omega >= 0.0 && plan->omega <= LLS_OMEGA_MAX)) {'),
    'cobs.c': ('if (block > length - in) {', 'if (block > length - in + 1u) {'),
}


def test_the_driver_catches_planted_bugs(tmp_path):
    _require_toolchain()
    firmware = tmp_path / 'firmware'
    shutil.copytree(fd.FIRMWARE / 'include', firmware / 'include')
    (firmware / 'src').mkdir()
    for name in ('cobs.c', 'crc32.c', 'framing.c', 'plan.c', 'protocol.c'):   # no board.c: a smaller build
        text = (fd.FIRMWARE / 'src' / name).read_text()
        if name in MUTANTS:
            old, new = MUTANTS[name]
            assert text.count(old) == 1, f'{name} changed: update MUTANTS'
            text = text.replace(old, new)
        (firmware / 'src' / name).write_text(text)
    exe = fd.build(tmp_path / 'build', firmware_dir=firmware)

    plans = fd.run(exe, '--seed', str(SEED), '--plans', str(CASES), timeout=600)
    assert plans.returncode == 1 and plans.summary.failures > 0, _explain(plans)
    assert 'a plan the model refuses was ACCEPTED' in plans.stdout, _explain(plans)

    decoder = fd.run(exe, '--seed', str(SEED), '--decoder', str(CASES), '--artifacts', str(tmp_path), timeout=600)
    assert decoder.returncode != 0, _explain(decoder)
    assert 'ERROR: AddressSanitizer: heap-buffer-overflow' in decoder.stderr, _explain(decoder)
    assert 'cobs.c' in decoder.stderr and 'CRASH [decoder]' in decoder.stderr, _explain(decoder)
    # the crashing case was saved, and replays to the same report
    crash = tmp_path / 'crash-decoder.bin'
    assert crash.is_file()
    again = fd.run(exe, str(crash), timeout=120)
    assert again.returncode != 0 and 'heap-buffer-overflow' in again.stderr, _explain(again)
