"""One run of scripts/run_stack.sh for the benchmarks: its summary and the CPU of its ROS processes."""
import json
import os
import re
import subprocess
import tempfile
import time
from pathlib import Path

from process_cpu import cpu_seconds

ROOT = Path(__file__).resolve().parent.parent
#: run_stack.sh's layouts: (its option, how the benchmarks name it). Lockstep's default is one-process.
LAYOUTS = {'one-process': (['--one-process'], 'bridge + controllers in one process'),
           'separate': (['--separate'], 'one process per node'),
           'composed': (['--composed'], 'controllers composed')}
LOCKSTEP_DEFAULT = 'one-process'
ROS_NODES = ('bridge', 'contact_detector', 'leg_angle_planner', 'crank_controller', 'swing_controller',
             'supervisor', 'controllers', 'graph')


def run_stack(duration: float, mode: str, domain: int, layout: str = None, extra=(),
              warm_up: float = 1.0, on_armed=None) -> dict:
    """One run_stack.sh run: its summary, the CPU of its ROS processes while armed (after ``warm_up`` s),
    their RSS growth [bytes] over that time, and the nodes' logs. ``layout``: a key of LAYOUTS (None:
    run_stack.sh's default for ``mode``). ``on_armed()``, if given, is called
    when that measurement starts."""
    env = dict(os.environ, ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST', ROS_DOMAIN_ID=str(domain))
    with tempfile.TemporaryDirectory() as tmp:
        cmd = [str(ROOT / 'scripts' / 'run_stack.sh'), '--duration', str(duration), '--mode', mode,
               '--log-dir', tmp, '--rt-priority', 'off'] + (LAYOUTS[layout][0] if layout else []) + list(extra)
        proc = subprocess.Popen(cmd, env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        pids, out = {}, []
        cpu0 = cpu1 = None
        t0 = t1 = None
        sup_log = Path(tmp, 'supervisor.log')
        os.set_blocking(proc.stdout.fileno(), False)
        while proc.poll() is None:
            for line in proc.stdout:
                out.append(line)
                m = re.search(r'started (\w+) \(pid (\d+)', line)
                if m and m.group(1) in ROS_NODES:
                    pids[m.group(1)] = int(m.group(2))
            if cpu0 is None and sup_log.exists() and 'bridge armed' in sup_log.read_text():
                time.sleep(warm_up)      # past the start-up
                cpu0, t0, rss0 = _cpu(pids), time.monotonic(), _rss(pids)
                if on_armed is not None:
                    on_armed()
            elif cpu0 is not None:
                reading = _cpu(pids)
                if len(reading['total']) == len(cpu0['total']):
                    cpu1, t1, rss1 = reading, time.monotonic(), _rss(pids)
            time.sleep(0.2)
        out.append(proc.stdout.read() or '')
        summary = Path(tmp, 'summary.json')
        if not summary.exists():
            return {'error': ''.join(out)[-600:]}
        result = json.loads(summary.read_text())
        if proc.returncode != 0:
            result['ended'] = f'run ended early (exit {proc.returncode}, bridge {result["bridge"].get("state")})'
        if cpu0 is not None and cpu1 is not None and t1 > t0:
            wall = t1 - t0
            result['cpu'] = {name: (cpu1['total'][name] - cpu0['total'][name]) / wall for name in cpu1['total']}
            result['physics_cpu'] = (cpu1['physics'] - cpu0['physics']) / wall
            result['rss_growth'] = {name: rss1[name] - rss0[name] for name in rss1 if name in rss0}
        result['logs'] = {p.stem: p.read_text(errors='replace') for p in Path(tmp).glob('*.log')}
        return result


def rss_bytes(pid: int) -> int:
    """Resident set size of process ``pid`` [bytes] (VmRSS)."""
    for line in Path(f'/proc/{pid}/status').read_text().splitlines():
        if line.startswith('VmRSS:'):
            return int(line.split()[1]) * 1024
    return 0


def _rss(pids: dict) -> dict:
    out = {}
    for name, pid in pids.items():
        try:
            out[name] = rss_bytes(pid)
        except (FileNotFoundError, ProcessLookupError):
            pass
    return out


def child_pids(pid: int) -> list:
    """The child processes of ``pid`` (Linux /proc)."""
    out = []
    for task in Path(f'/proc/{pid}/task').iterdir():
        try:
            out += [int(c) for c in (task / 'children').read_text().split()]
        except (FileNotFoundError, ProcessLookupError):
            pass
    return out


def _cpu(pids: dict) -> dict:
    """CPU seconds of each ROS process, and of the simulated boards (the bridges' child processes)."""
    total, physics = {}, 0.0
    for name, pid in pids.items():
        try:
            total[name] = cpu_seconds(pid)
            for child in child_pids(pid) if name in ('bridge', 'graph') else ():
                physics += cpu_seconds(child)
        except (FileNotFoundError, ProcessLookupError):
            pass
    return {'total': total, 'physics': physics}




def reference_gait(duration: float, domain: int, smoke: bool) -> tuple:
    """(what it is, its summary: strides, mean_speed; or error) of the MuJoCo gait a hardware run is
    judged against: a lockstep run of the graph, or, for a ``--smoke`` run, the standalone loop (the
    same wiring without ROS, in this process: the smoke checks the script, not the figure)."""
    if not smoke:
        return 'lockstep MuJoCo reference', run_stack(duration, 'lockstep', domain)
    import math

    from lls_control.contact_events import EventKind
    from lls_sim.mujoco_model.runner import RunConfig, run

    result = run(RunConfig(speed=1.0, duration=duration))
    t, x, y = result.log['t'], result.log['x'], result.log['y']
    half = len(t) // 2
    speed = math.hypot(x[-1] - x[half], y[-1] - y[half]) / (t[-1] - t[half])
    strides = sum(e.kind == EventKind.TOUCHDOWN and e.side == 'left' for e in result.events)
    return 'standalone-loop reference (--smoke)', {'strides': strides, 'mean_speed': speed}
