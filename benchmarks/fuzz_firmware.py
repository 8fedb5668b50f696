"""Fuzz the board firmware's C input paths under AddressSanitizer and UBSan (a script, not CI).

    source scripts/env.sh
    python benchmarks/fuzz_firmware.py [--smoke] [--decoder N] [--plans N] [--encoder N] [--board N]
                                       [--seed S] [--build DIR] [--no-model] [--strict]

1. builds the fuzz driver (ros2_ws/src/lls_board/firmware/test/fuzz/fuzz_firmware.c with gcc
   -fsanitize=address,undefined,float-cast-overflow -fno-sanitize-recover=all, over its own copy of
   the firmware sources) into ros2_ws/build_firmware/fuzz (gitignored);
2. replays the corpus (firmware/test/fuzz/corpus);
3. runs random cases: 10^6 of the frame decoder and 10^6 of the plan validator (the defaults),
   10^5 of the encoders, 10^4 board sessions (the board's receive path), each checked inside the
   driver against rules of its own written from docs/serial_protocol.md;
4. holds every plan case's C verdict against the model, lls_control.leg_plans.plan_problem
   (--no-model: skip; it needs the workspace on the path, scripts/env.sh).
Prints the counts and the times; exits 1 on any failure or sanitizer report. --smoke: 10^4 cases
of each (test_fuzz_firmware.py runs the same in the suite). The known deviations the driver prints
(firmware bugs it waits on, each matched narrowly) are failures with --strict.
The times are this machine's under whatever else runs on it; the counts do not depend on them.
"""
import argparse
import subprocess
import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(REPO / 'ros2_ws' / 'src' / 'lls_board' / 'test'))
import fuzz_driver as fd  # noqa: E402

DEFAULT_BUILD = REPO / 'ros2_ws' / 'build_firmware' / 'fuzz'


def count(text):
    return int(float(text))


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    ap.add_argument('--smoke', action='store_true', help='10^4 cases of each target')
    ap.add_argument('--decoder', type=count, default=None, help='decoder cases (default 10^6)')
    ap.add_argument('--plans', type=count, default=None, help='plan validator cases (default 10^6)')
    ap.add_argument('--encoder', type=count, default=None, help='encoder cases (default 10^5)')
    ap.add_argument('--board', type=count, default=None, help='board sessions (default 10^4)')
    ap.add_argument('--seed', type=int, default=1)
    ap.add_argument('--build', type=Path, default=DEFAULT_BUILD, help=f'build directory (default {DEFAULT_BUILD})')
    ap.add_argument('--no-model', action='store_true', help='skip the check against plan_problem')
    ap.add_argument('--strict', action='store_true', help='known deviations are failures')
    args = ap.parse_args()
    small = 10_000
    n = {'decoder': args.decoder if args.decoder is not None else (small if args.smoke else 1_000_000),
         'plans': args.plans if args.plans is not None else (small if args.smoke else 1_000_000),
         'encoder': args.encoder if args.encoder is not None else (small if args.smoke else 100_000),
         'board': args.board if args.board is not None else small}
    strict = ['--strict'] if args.strict else []
    failed = False
    t_start = time.monotonic()

    problem = fd.toolchain_problem()
    if problem:
        print(f'fuzz_firmware: {problem}', file=sys.stderr)
        return 1
    t0 = time.monotonic()
    exe = fd.build(args.build)
    print(f'==> build: {exe.relative_to(REPO) if exe.is_relative_to(REPO) else exe} ({time.monotonic() - t0:.1f} s)')

    t0 = time.monotonic()
    r = fd.run(exe, '--corpus', str(fd.CORPUS), *strict)
    print(f'==> corpus: {r.summary.corpus_files} files, exit {r.returncode} ({time.monotonic() - t0:.2f} s)')
    if r.returncode != 0 or r.summary.failures != 0:
        print(r.stdout + r.stderr)
        failed = True

    t0 = time.monotonic()
    r = fd.run(exe, '--seed', str(args.seed), '--decoder', str(n['decoder']), '--encoder', str(n['encoder']),
               '--board', str(n['board']), *strict)
    print(f'==> random cases, seed {args.seed} ({time.monotonic() - t0:.1f} s):')
    print('\n'.join('    ' + line for line in r.stdout.splitlines() if not line.startswith('fuzz_firmware:')))
    if r.returncode != 0 or r.summary.failures != 0 or any(r.summary.cases.get(k) != n[k]
                                                            for k in ('decoder', 'encoder', 'board')):
        print(r.stderr)
        failed = True

    # The plans last, their records streamed to the model as they come.
    t0 = time.monotonic()
    with tempfile.TemporaryFile() as err:
        proc = subprocess.Popen([str(exe), '--emit-plans', '-', '--seed', str(args.seed), '--plans', str(n['plans']),
                                 *strict], stdout=subprocess.PIPE, stderr=err, stdin=subprocess.DEVNULL)
        records = mismatches = 0
        described = []
        verdicts = {}
        t_model = 0.0
        chunk = fd.RECORD.size * 50_000
        while True:
            data = proc.stdout.read(chunk)
            if not data:
                break
            if args.no_model:
                records += len(data) // fd.RECORD.size
                continue
            t1 = time.monotonic()
            k, m, d, v = fd.model_mismatches(data, limit=10 - len(described))
            t_model += time.monotonic() - t1
            records, mismatches = records + k, mismatches + m
            described += d
            for name, c in v.items():
                verdicts[name] = verdicts.get(name, 0) + c
        rc = proc.wait()
        err.seek(0)
        text = err.read().decode(errors='replace')
    s = fd.parse_summary(text)
    print(f'==> plan validator, seed {args.seed} ({time.monotonic() - t0:.1f} s):')
    print('\n'.join('    ' + line for line in text.splitlines() if not line.startswith('fuzz_firmware:')))
    if rc != 0 or s.failures != 0 or s.cases.get('plans') != n['plans'] or records != n['plans']:
        failed = True
    if args.no_model:
        print(f'==> model: skipped ({records} plan records)')
    else:
        print(f'==> model: {records} plan cases against lls_control.leg_plans.plan_problem: {mismatches} mismatches '
              f'({t_model:.1f} s of Python)')
        print('    the model\'s verdicts: ' + ', '.join(f'{k} {v}' for k, v in sorted(verdicts.items())))
        for line in described:
            print('    ' + line)
        failed = failed or mismatches > 0

    total = sum(n[k] for k in ('decoder', 'plans', 'encoder', 'board'))
    print(f'==> {total} random cases in all; {time.monotonic() - t_start:.1f} s; '
          f'{"FAILED" if failed else "no failure"}')
    return 1 if failed else 0


if __name__ == '__main__':
    sys.exit(main())
