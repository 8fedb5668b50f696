"""Start and stop ROS node processes from tests, leaving nothing running.

``ProcessGroup.start()`` runs a command in its own session / process group
with stdout and stderr going to a log file; ``stop()`` / ``stop_all()`` send
SIGINT (what Ctrl-C does), then SIGTERM, then SIGKILL to that process group,
waiting between steps; then SIGKILL to every descendant still alive (run_stack.sh
starts each node in a process group of its own, ``set -m``: a run_stack.sh killed
before its own stop had ended would leave nodes running in the test's domain, which
the next test is given). The ``processes`` fixture (tests/conftest.py) calls
``stop_all()`` on teardown, also when the test failed.

Helpers: ``wait_for_line()`` (a regex in a log, failing early if the process
dies) and ``wait_for_node()`` (a node in the ROS graph, checked by a small
rclpy probe that does not rely on the project's ``ros2`` command).
"""
import os
import re
import signal
import subprocess
import sys
import time
from pathlib import Path

DEFAULT_SIGINT_TIMEOUT = 5.0
DEFAULT_SIGTERM_TIMEOUT = 3.0
LOG_TAIL_CHARS = 3000

NODE_PROBE = r'''
import sys, time
import rclpy
wanted, timeout = sys.argv[1], float(sys.argv[2])
rclpy.init()
node = rclpy.create_node('_wait_for_node_probe')
deadline = time.monotonic() + timeout
found = False
while time.monotonic() < deadline and not found:
    names = {ns.rstrip('/') + '/' + n for n, ns in node.get_node_names_and_namespaces()}
    found = wanted in names
    if not found:
        time.sleep(0.1)
node.destroy_node()
rclpy.shutdown()
sys.exit(0 if found else 1)
'''


def read_text(path):
    """The file's text ('' if it does not exist yet)."""
    try:
        return Path(path).read_text(errors='replace')
    except FileNotFoundError:
        return ''


def tail(text, chars=LOG_TAIL_CHARS):
    """The end of ``text``, for failure messages."""
    return text if len(text) <= chars else '...' + text[-chars:]


class ProcessGroup:
    """Processes started by one test (or one module); each in its own process group."""

    def __init__(self, log_dir):
        self.log_dir = Path(log_dir)
        self.started = []

    def start(self, name, argv, env, log_dir=None, cwd=None):
        """Start ``argv``; return its Popen, with ``.name`` and ``.log_path`` set."""
        directory = Path(log_dir) if log_dir is not None else self.log_dir
        directory.mkdir(parents=True, exist_ok=True)
        log_path = directory / f'{name}.log'
        with open(log_path, 'wb') as log:
            process = subprocess.Popen(
                [str(a) for a in argv], env=env, cwd=cwd, stdin=subprocess.DEVNULL,
                stdout=log, stderr=subprocess.STDOUT, start_new_session=True)
        process.name = name
        process.log_path = log_path
        self.started.append(process)
        return process

    def stop(self, process, sigint_timeout=DEFAULT_SIGINT_TIMEOUT,
             sigterm_timeout=DEFAULT_SIGTERM_TIMEOUT):
        """SIGINT, then SIGTERM, then SIGKILL the process's group, then its descendants still alive; return
        its exit code."""
        descendants = descendant_pids(process.pid)
        for sig, timeout in ((signal.SIGINT, sigint_timeout),
                             (signal.SIGTERM, sigterm_timeout),
                             (signal.SIGKILL, None)):
            if process.poll() is not None:
                break
            self._signal_group(process, sig)
            try:
                process.wait(timeout=timeout)
            except subprocess.TimeoutExpired:
                continue
        self._reap_group(process)
        code = process.wait()
        for pid in descendants:
            try:
                os.kill(pid, signal.SIGKILL)
            except (ProcessLookupError, PermissionError):
                pass
        return code

    def stop_all(self):
        """Stop every process started here, newest first."""
        for process in reversed(self.started):
            self.stop(process)

    def logs(self):
        """``{name: log text}`` of every process (for failure reports)."""
        return {p.name: read_text(p.log_path) for p in self.started}

    @staticmethod
    def _signal_group(process, sig):
        try:
            os.killpg(process.pid, sig)
        except ProcessLookupError:
            pass

    @staticmethod
    def _reap_group(process):
        """SIGKILL whatever is left in the group once its leader has exited."""
        try:
            os.killpg(process.pid, signal.SIGKILL)
        except (ProcessLookupError, PermissionError):
            pass


def descendant_pids(pid):
    """The PIDs of every living descendant of ``pid`` (from /proc: each process's parent)."""
    children = {}
    for entry in Path('/proc').iterdir():
        if not entry.name.isdigit():
            continue
        try:
            stat = (entry / 'stat').read_text()
        except OSError:
            continue
        ppid = int(stat.rsplit(')', 1)[1].split()[1])
        children.setdefault(ppid, []).append(int(entry.name))
    found, todo = [], [pid]
    while todo:
        for child in children.get(todo.pop(), ()):
            found.append(child)
            todo.append(child)
    return found


def wait_for_line(log_path, pattern, timeout=10.0, process=None):
    """Wait until a line of ``log_path`` matches regex ``pattern``; return the match.

    Fails (AssertionError with the log's tail) on timeout, or at once if
    ``process`` exits first.
    """
    regex = re.compile(pattern, re.MULTILINE)
    deadline = time.monotonic() + timeout
    while True:
        text = read_text(log_path)
        match = regex.search(text)
        if match:
            return match
        if process is not None and process.poll() is not None:
            text = read_text(log_path)
            match = regex.search(text)
            if match:
                return match
            raise AssertionError(
                f'{getattr(process, "name", "process")} exited with {process.returncode} '
                f'before printing /{pattern}/; log:\n{tail(text)}')
        if time.monotonic() > deadline:
            raise AssertionError(
                f'/{pattern}/ not seen in {log_path} within {timeout} s; log:\n{tail(text)}')
        time.sleep(0.05)


def wait_for_node(env, node_name, timeout=10.0):
    """Wait until ``node_name`` (``/ns/name``) is in the ROS graph of ``env``'s domain."""
    full_name = '/' + node_name.lstrip('/')
    result = subprocess.run(
        [sys.executable, '-c', NODE_PROBE, full_name, str(timeout)], env=env,
        stdin=subprocess.DEVNULL, capture_output=True, text=True, timeout=timeout + 30)
    assert result.returncode == 0, (
        f'node {full_name} not seen in ROS_DOMAIN_ID={env.get("ROS_DOMAIN_ID")} within '
        f'{timeout} s\n{result.stderr}')


def node_log(log_dir, name):
    """What node ``name`` logged in a run_stack.sh run: its own NODE.log, or, where it ran in one process
    with the others (the lockstep default), that process's graph.log (each line tagged [name])."""
    own = Path(log_dir, f'{name}.log')
    return (own if own.exists() else Path(log_dir, 'graph.log')).read_text()
