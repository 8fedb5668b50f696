"""lls_control.nodes.realtime: the environment setting, SCHED_FIFO on every thread, the frozen heap.

Scheduling is changed in a child process (never in the test runner), and the
child reports what the kernel says of each of its threads afterwards.
"""
import json
import os
import subprocess
import sys

import pytest

from lls_control.nodes.realtime import priority_from_env

CHILD = r'''
import gc, json, os, threading, time
from lls_control.nodes.realtime import freeze_heap, set_fifo_priority
stop = threading.Event()
workers = [threading.Thread(target=stop.wait) for _ in range(3)]   # like the middleware's threads
for w in workers:
    w.start()
changed, message = set_fifo_priority(7)
policies = {tid: [os.sched_getscheduler(tid), os.sched_getparam(tid).sched_priority]
            for tid in map(int, os.listdir('/proc/self/task'))}
again, _ = set_fifo_priority(7)
freeze_heap()
frozen = gc.get_freeze_count()
stop.set()
for w in workers:
    w.join()
print(json.dumps({'changed': changed, 'again': again, 'message': message, 'policies': policies,
                  'frozen': frozen, 'fifo': os.SCHED_FIFO}))
'''


@pytest.mark.parametrize('raw,expected', [('', None), ('off', None), ('OFF', None), ('0', None),
                                          ('10', 10), (' 99 ', 99), ('1', 1)])
def test_priority_from_env(raw, expected):
    assert priority_from_env({'LLS_RT_PRIORITY': raw}) == expected
    assert priority_from_env({}) is None


@pytest.mark.parametrize('raw', ['100', '-3', 'high', '1.5'])
def test_bad_priorities_are_rejected_with_the_allowed_range(raw):
    with pytest.raises(ValueError, match=r'LLS_RT_PRIORITY must be an integer in \[1, 99\] or "off"'):
        priority_from_env({'LLS_RT_PRIORITY': raw})


def test_every_thread_goes_to_fifo_and_the_heap_is_frozen():
    out = subprocess.run([sys.executable, '-c', CHILD], capture_output=True, text=True, timeout=60,
                         env=dict(os.environ))
    assert out.returncode == 0, out.stderr
    r = json.loads(out.stdout)
    assert r['frozen'] > 1000                     # the interpreter's own objects at least
    if 'not permitted' in r['message']:
        pytest.skip(f"no real-time scheduling here: {r['message']}")
    assert len(r['policies']) == 4 and r['changed'] == 4, r
    assert all(policy == [r['fifo'], 7] for policy in r['policies'].values()), r
    assert r['again'] == 0                        # idempotent: nothing left to change
    assert r['message'] == 'SCHED_FIFO priority 7 on 4 thread(s)'
