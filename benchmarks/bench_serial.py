"""Serial link benchmark: the bridge (serial backend) against the board emulator at 1 kHz over a pty.

    source scripts/env.sh && python benchmarks/bench_serial.py [--duration 20]

Runs the emulator (real time, SCHED_FIFO where allowed), the bridge node with
``backend:=serial`` and a light command source (tests/board_host_probe.py:
answers every /joint_states sample for both controllers), arms the bridge,
and over ``--duration`` seconds of armed running prints

* the sustained STATE frame rate received by the host and the delivered
  fraction (frames received / (received + lost in sequence gaps));
* the round trip command -> the first STATE frame whose ``last_command_seq``
  is that command (the board applied it), p50 / p99 (SerialBackend's own
  measurement, published on /diagnostics);
* the CPU use of the bridge process (utime + stime from /proc);

then the same against a board with its motors unplugged (the emulator's
``--no-physics``: firmware, watchdog and wire without MuJoCo, so the board
takes little of the 2 cores it shares with the host here; on the robot it
has its own processor), and the same link figures for the controllers in
one process without ROS (``python -m lls_sim.board.host_loop``), the light
host.

Every process started here is stopped (by PID, process group) at the end.
"""
from __future__ import annotations

import argparse
import json
import os
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from lls_sim.board.emulator_cli import chrt_prefix   # the host side at SCHED_FIFO 15 (HOST_PRIORITY)
from process_cpu import cpu_seconds

REPO = Path(__file__).resolve().parent.parent
EMULATOR = REPO / 'scripts' / 'board_emulator.py'
PROBE = REPO / 'tests' / 'board_host_probe.py'


def last_diagnostics(out: Path) -> dict:
    try:
        lines = (out / 'diagnostics.jsonl').read_text().splitlines()
    except FileNotFoundError:
        return {}
    return json.loads(lines[-1]) if lines else {}


def wait_until(predicate, timeout: float, what: str) -> None:
    deadline = time.monotonic() + timeout
    while not predicate():
        if time.monotonic() > deadline:
            raise RuntimeError(f'timed out waiting for {what}')
        time.sleep(0.1)


def start(argv, log: Path, env) -> subprocess.Popen:
    return subprocess.Popen([str(a) for a in argv], env=env, stdout=open(log, 'wb'), stderr=subprocess.STDOUT,
                            stdin=subprocess.DEVNULL, start_new_session=True)


def stop(proc: subprocess.Popen) -> None:
    for sig, wait in ((signal.SIGINT, 5), (signal.SIGTERM, 3), (signal.SIGKILL, 3)):
        if proc.poll() is not None:
            return
        try:
            os.killpg(proc.pid, sig)
            proc.wait(timeout=wait)
        except (ProcessLookupError, subprocess.TimeoutExpired):
            continue


def run(duration: float, workdir: Path, env, emulator_args=()) -> dict:
    link, out = workdir / 'board', workdir / 'probe'
    out.mkdir()
    procs = []
    try:
        emulator = start([sys.executable, EMULATOR, '--link', link, *emulator_args], workdir / 'emulator.log', env)
        procs.append(emulator)
        wait_until(link.exists, 30, 'the emulator')
        bridge = start([*chrt_prefix(), 'ros2', 'run', 'lls_sim', 'bridge', '--ros-args', '-p', 'backend:=serial',
                        '-p', 'stepping:=realtime', '-p', f'port:={link}', '-p', 'diagnostics_period:=0.5'],
                       workdir / 'bridge.log', env)
        procs.append(bridge)
        procs.append(start([*chrt_prefix(), sys.executable, PROBE, out], workdir / 'probe.log', env))
        wait_until(lambda: last_diagnostics(out).get('link') == 'up', 60, 'the bridge on /diagnostics')
        (out / 'arm.request').touch()
        wait_until(lambda: last_diagnostics(out).get('state') == 'armed', 30, 'arming')
        time.sleep(1.0)
        d0, c0, t0 = last_diagnostics(out), cpu_seconds(bridge.pid), time.monotonic()
        time.sleep(duration)
        d1, c1, t1 = last_diagnostics(out), cpu_seconds(bridge.pid), time.monotonic()
        wall = float(d1['wall']) - float(d0['wall'])
        rx = int(d1['frames_rx']) - int(d0['frames_rx'])
        lost = int(d1['frames_dropped']) - int(d0['frames_dropped'])
        return {'state': d1['state'], 'frame_rate': rx / wall, 'delivered': rx / max(rx + lost, 1),
                'lost': lost, 'rtt_p50_ms': float(d1['rtt_all_p50_ms']), 'rtt_p99_ms': float(d1['rtt_all_p99_ms']),
                'rtt_samples': int(d1['rtt_samples']), 'cpu': (c1 - c0) / (t1 - t0),
                'bad_frames': int(d1['bad_frames']) - int(d0['bad_frames'])}
    finally:
        for proc in reversed(procs):
            stop(proc)


def run_host_loop(duration: float, workdir: Path, env) -> dict:
    """The controllers in one process over SerialBackend (lls_sim.board.host_loop): the link without ROS."""
    link = workdir / 'board2'
    emulator = start([sys.executable, EMULATOR, '--link', link], workdir / 'emulator2.log', env)
    try:
        wait_until(link.exists, 30, 'the emulator')
        t0 = time.monotonic()
        host = subprocess.run([*chrt_prefix(), sys.executable, '-m', 'lls_sim.board.host_loop', str(link),
                               '--duration', str(duration)], env=env, capture_output=True, text=True,
                              timeout=duration + 60)
        d = json.loads(host.stdout.splitlines()[-1])
        wall = time.monotonic() - t0
        rx, lost = int(d['frames_rx']), int(d['frames_dropped'])
        return {'armed': d['armed'], 'frame_rate': rx / wall, 'delivered': rx / max(rx + lost, 1),
                'rtt_p50_ms': d['rtt_ms'][0], 'rtt_p99_ms': d['rtt_ms'][1], 'lost': lost,
                'bad_frames': int(d['bad_frames'])}
    finally:
        stop(emulator)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    ap.add_argument('--duration', type=float, default=20.0, help='armed seconds measured')
    args = ap.parse_args(argv)
    env = dict(os.environ, ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST',
               ROS_DOMAIN_ID=os.environ.get('ROS_DOMAIN_ID', '77'))
    for title, emulator_args in (
            ('serial link benchmark', ()),
            ('the same against a board with its motors unplugged (--no-physics: the emulator without '
             'MuJoCo, nearly off the host\'s cores, as the robot\'s board is)', ('--no-physics',))):
        with tempfile.TemporaryDirectory(prefix='bench_serial_') as tmp:
            try:
                r = run(args.duration, Path(tmp), env, emulator_args)
            except (RuntimeError, KeyError) as err:
                print(f'bench_serial: FAILED: {err}')
                for log in sorted(Path(tmp).glob('*.log')):
                    print(f'--- {log.name}\n{log.read_text(errors="replace")[-1500:]}')
                return 1
        print(f'{title} ({os.cpu_count()} cores, {args.duration:g} s armed at 1 kHz over a pty)')
        print(f'  state frames received   {r["frame_rate"]:8.1f} /s   (bridge state: {r["state"]})')
        print(f'  delivered               {100 * r["delivered"]:8.3f} %   ({r["lost"]} lost, {r["bad_frames"]} bad)'
              f'   target >= 99.9 %')
        print(f'  round trip p50 / p99    {r["rtt_p50_ms"]:.3f} / {r["rtt_p99_ms"]:.3f} ms (command -> STATE that '
              f'applied it, {r["rtt_samples"]} samples)   target p99 < 2 ms')
        print(f'  bridge process CPU      {100 * r["cpu"]:8.1f} % of one core')
        ok = r['delivered'] >= 0.999 and r['rtt_p99_ms'] < 2.0
        print('  targets: ' + ('met' if ok else 'NOT met'))
    with tempfile.TemporaryDirectory(prefix='bench_serial_') as tmp:
        h = run_host_loop(args.duration, Path(tmp), env)
    print(f'controllers in one process over the same link (lls_sim.board.host_loop, no ROS), '
          f'{"armed throughout" if h["armed"] else "DISARMED before the end"}:')
    print(f'  state frames received   {h["frame_rate"]:8.1f} /s   (incl. start-up)')
    print(f'  delivered               {100 * h["delivered"]:8.3f} %   ({h["lost"]} lost, {h["bad_frames"]} bad)')
    print(f'  round trip p50 / p99    {h["rtt_p50_ms"]:.3f} / {h["rtt_p99_ms"]:.3f} ms')
    ok = h['delivered'] >= 0.999 and h['rtt_p99_ms'] < 2.0
    print('  targets: ' + ('met' if ok else 'NOT met'))
    return 0


if __name__ == '__main__':
    sys.exit(main())
