"""The test harness stops what a test started, also what lives in process groups of its own.

run_stack.sh starts each node in a process group of its own (``set -m``). A
run_stack.sh killed before its own stop of the nodes had ended would leave them
running in the test's ROS domain, which the next test is given.
"""
import os
import sys
import time

from ros_processes import ProcessGroup, descendant_pids

#: a parent that starts a child in a new session (a process group of its own), prints its PID, ignores
#: SIGINT and SIGTERM, and sleeps: only SIGKILL stops it, and that one never reaches the child's group
PARENT = r'''
import signal, subprocess, sys, time
signal.signal(signal.SIGINT, signal.SIG_IGN)
signal.signal(signal.SIGTERM, signal.SIG_IGN)
child = subprocess.Popen([sys.executable, '-c', 'import time; time.sleep(600)'], start_new_session=True)
print(child.pid, flush=True)
time.sleep(600)
'''


def alive(pid):
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    try:
        with open(f'/proc/{pid}/stat') as fh:
            return fh.read().rsplit(')', 1)[1].split()[0] != 'Z'
    except OSError:                         # gone between the two looks
        return False


def test_a_child_in_a_group_of_its_own_is_stopped_with_its_parent(tmp_path):
    group = ProcessGroup(tmp_path)
    parent = group.start('parent', [sys.executable, '-c', PARENT], dict(os.environ))
    deadline = time.monotonic() + 30
    while not parent.log_path.read_text().strip():
        assert time.monotonic() < deadline and parent.poll() is None
        time.sleep(0.05)
    child = int(parent.log_path.read_text().split()[0])
    assert child in descendant_pids(parent.pid) and os.getpgid(child) != os.getpgid(parent.pid)
    group.stop(parent, sigint_timeout=0.2, sigterm_timeout=0.2)
    deadline = time.monotonic() + 10
    while alive(child) and time.monotonic() < deadline:
        time.sleep(0.05)
    assert not alive(child)
