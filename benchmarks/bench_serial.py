"""Serial link benchmark, protocol v2: the host loop against the board emulator over a pty, in real time.

    source scripts/env.sh && python benchmarks/bench_serial.py [--duration 20]

Runs the emulator (time scale 1.0, SCHED_FIFO where allowed; the 1 kHz leg
servo on the board) and the host's gait controller without ROS
(``python -m lls_sim.bridge.host_loop``: plans at stride rate, a heartbeat
every 20 ms), for ``--duration`` seconds of board time, and prints

* the gait from the emulator's ground truth: strides, mean speed, robot time;
* the link: board frames per second received, the delivered fraction
  (received / (received + lost in sequence gaps)), bad frames, contact events,
  plans sent / re-sent / refused, plans the board ran late;
* the CPU of the host process and of the emulator (utime + stime from /proc).

then the same with 1 % of the bytes damaged both ways (``--corrupt``), and the
link figures against a board with its motors unplugged (``--no-physics``: the
board takes little of the 2 cores it shares with the host here). Timing is
printed, never asserted. Every process started here is stopped by its PID.
"""
from __future__ import annotations

import argparse
import json
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from lls_sim.board.emulator import TruthLog
from lls_sim.realtime_priority import chrt_prefix   # the host side at SCHED_FIFO 15 (HOST_PRIORITY)
from process_cpu import cpu_seconds

REPO = Path(__file__).resolve().parent.parent
EMULATOR = REPO / 'scripts' / 'board_emulator.py'


def stop(proc: subprocess.Popen) -> None:
    if proc.poll() is None:
        proc.send_signal(signal.SIGINT)
        try:
            proc.wait(timeout=10)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait()


def run(duration: float, workdir: Path, emulator_args=()) -> dict:
    link, truth = workdir / 'board', workdir / 'truth.csv'
    emulator = subprocess.Popen([sys.executable, str(EMULATOR), '--link', str(link), '--truth-log', str(truth),
                                 *emulator_args], stdout=open(workdir / 'emulator.log', 'wb'),
                                stderr=subprocess.STDOUT, start_new_session=True)
    try:
        deadline = time.monotonic() + 30
        while not link.exists():
            if emulator.poll() is not None or time.monotonic() > deadline:
                raise RuntimeError((workdir / 'emulator.log').read_text())
            time.sleep(0.05)
        e0, t0 = cpu_seconds(emulator.pid), time.monotonic()
        host = subprocess.Popen([*chrt_prefix(), sys.executable, '-m', 'lls_sim.bridge.host_loop', str(link),
                                 '--duration', str(3 * duration + 10), '--board-duration', str(duration)],
                                stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        host_cpu = 0.0
        while host.poll() is None:
            host_cpu = max(host_cpu, cpu_seconds(host.pid))
            time.sleep(0.2)
        out = host.stdout.read()
        wall = time.monotonic() - t0
        emulator_cpu = cpu_seconds(emulator.pid) - e0
    finally:
        stop(emulator)
    try:
        result = json.loads(out.splitlines()[-1])
    except (IndexError, json.JSONDecodeError):
        raise RuntimeError(f'host_loop failed: {out}') from None
    result.update(wall=wall, host_cpu=host_cpu, emulator_cpu=emulator_cpu)
    if truth.exists() and '--no-physics' not in emulator_args:
        result['strides'], result['speed'], result['robot_time'] = TruthLog.gait(truth)
    return result


def report(title: str, r: dict) -> None:
    rx, lost = int(r['frames_rx']), int(r['frames_dropped'])
    board_s = float(r['board_seconds'])
    print(f'\n{title}')
    if 'strides' in r:
        print(f'  gait: {r["strides"]} strides in {r["robot_time"]:.1f} s of robot time at {r["speed"]:.3f} m/s '
              f'(armed to the end: {r["armed"]}, fault: {r["fault"] or "none"})')
    print(f'  link: {rx / max(board_s, 1e-9):.0f} board frames per board second, delivered '
          f'{rx / max(rx + lost, 1):.4f}, bad frames {r["bad_frames"]} (board side {r.get("board_rx_bad_frames")}), '
          f'{r["frames_tx"]} frames sent')
    print(f'  events {r["events_rx"]} (+{r["event_repeats"]} repeats dropped), plans sent {r["plans_sent"]} '
          f're-sent {r["plans_resent"]} refused {len(r["refusals"])}, board plans late {r.get("board_plans_late")}')
    print(f'  CPU over {r["wall"]:.1f} s wall ({board_s:.1f} s board): host {100 * r["host_cpu"] / r["wall"]:.1f} % '
          f'of a core, emulator {100 * r["emulator_cpu"] / r["wall"]:.1f} %')


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    ap.add_argument('--duration', type=float, default=20.0, help='board seconds per run')
    ap.add_argument('--smoke', action='store_true', help='a short run: the script runs and prints its figures (the suite runs it; the figures mean nothing)')
    args = ap.parse_args(argv)
    if args.smoke:
        args.duration = 1.0
    with tempfile.TemporaryDirectory(prefix='bench_serial_') as tmp:
        for title, extra in (('clean link, physics (time scale 1.0)', ()),
                             ('1 % of the bytes damaged both ways', ('--corrupt', '0.01', '--corrupt-rx', '0.01')),
                             ('motors unplugged (--no-physics)', ('--no-physics',))):
            work = Path(tmp) / title.split()[0]
            work.mkdir()
            report(title, run(args.duration, work, extra))
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
