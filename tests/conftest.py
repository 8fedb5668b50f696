"""Shared pytest fixtures for tests that run ROS 2 nodes.

* ``ros_env``: the environment of ``source scripts/env.sh`` (computed once
  per session), with ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST and a
  ROS_DOMAIN_ID of this test's own (1..100, unique across the tests of a
  session and across concurrently running sessions: one lock file per id).
* ``ros_env_factory``: the same for wider-scoped fixtures
  (``env = ros_env_factory.acquire()`` ... ``ros_env_factory.release(env)``).
* ``processes``: a ProcessGroup (tests/ros_processes.py); every process it
  started is stopped on teardown (SIGINT, SIGTERM, SIGKILL), and the logs of
  a failed test are printed.
* ``ros_imports``: makes the workspace's Python packages (e.g. lls_msgs_py)
  and scripts/ros2cli importable in the test process itself.

If the workspace is not built, every test using these fails with a message
telling to run scripts/setup.sh.
"""
import ctypes
import errno
import fcntl
import importlib.util
import os
import subprocess
import sys
import time
from pathlib import Path

import pytest

# pytest.ini uses --import-mode=importlib, which does not put tests/ on sys.path:
# do it here, so that test modules can `from ros_processes import ...`.
sys.path.insert(0, str(Path(__file__).resolve().parent))
from ros_processes import ProcessGroup  # noqa: E402

REPO_ROOT = Path(__file__).resolve().parent.parent
ENV_SCRIPT = REPO_ROOT / 'scripts' / 'env.sh'
WORKSPACE_SETUP = REPO_ROOT / 'ros2_ws' / 'install' / 'setup.bash'
DOMAIN_IDS = range(1, 101)
DOMAIN_LOCK_DIR = Path('/tmp/lls_ros_domain_ids')
ENV_ATTEMPTS = 3


def sourced_environment():
    """``os.environ`` after ``source scripts/env.sh`` (retried: a rebuild may be running)."""
    if not WORKSPACE_SETUP.is_file():
        pytest.fail(f'The ROS workspace is not built ({WORKSPACE_SETUP} is missing): '
                    'run scripts/setup.sh first.', pytrace=False)
    command = f'source "{ENV_SCRIPT}" && env -0'
    for attempt in range(ENV_ATTEMPTS):
        result = subprocess.run(['bash', '-c', command], cwd=REPO_ROOT, capture_output=True,
                                stdin=subprocess.DEVNULL, timeout=60)
        if result.returncode == 0:
            break
        time.sleep(2.0 * (attempt + 1))
    else:
        pytest.fail(f'`source scripts/env.sh` failed: {result.stderr.decode(errors="replace")}'
                    'Run scripts/setup.sh first.', pytrace=False)
    pairs = (item.split('=', 1) for item in result.stdout.decode().split('\0') if '=' in item)
    env = dict(pairs)
    env['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
    env.pop('ROS_DOMAIN_ID', None)
    return env


class DomainIdAllocator:
    """Hands out ROS_DOMAIN_IDs, each held through an exclusive flock on a file under /tmp.

    A flock lasts as long as its file stays open and is dropped by the kernel
    when the process dies, so a crashed session never leaks an id.
    """

    def __init__(self, ids=DOMAIN_IDS, lock_dir=DOMAIN_LOCK_DIR):
        self.ids = ids
        self.lock_dir = Path(lock_dir)
        self.held = {}

    def acquire(self):
        """A free domain id (now held by this process)."""
        self.lock_dir.mkdir(parents=True, exist_ok=True)
        for domain_id in self.ids:
            if domain_id in self.held:
                continue
            handle = open(self.lock_dir / f'{domain_id}.lock', 'a')
            try:
                fcntl.flock(handle, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except OSError as error:
                handle.close()
                if error.errno in (errno.EAGAIN, errno.EACCES):
                    continue
                raise
            self.held[domain_id] = handle
            return domain_id
        raise RuntimeError(f'no free ROS_DOMAIN_ID in {self.ids.start}..{self.ids.stop - 1}')

    def release(self, domain_id):
        """Give ``domain_id`` back."""
        handle = self.held.pop(domain_id, None)
        if handle is not None:
            fcntl.flock(handle, fcntl.LOCK_UN)
            handle.close()

    def release_all(self):
        for domain_id in list(self.held):
            self.release(domain_id)


class RosEnvFactory:
    """Environment dicts of the sourced workspace, each with its own ROS_DOMAIN_ID."""

    def __init__(self, base_env, allocator):
        self.base_env = base_env
        self.allocator = allocator

    def acquire(self):
        """A fresh env dict with a newly allocated ROS_DOMAIN_ID."""
        env = dict(self.base_env)
        env['ROS_DOMAIN_ID'] = str(self.allocator.acquire())
        return env

    def release(self, env):
        """Free the env's ROS_DOMAIN_ID (call once every process using it is stopped)."""
        self.allocator.release(int(env['ROS_DOMAIN_ID']))


@pytest.fixture(scope='session')
def ros_base_env():
    """The sourced environment, without a ROS_DOMAIN_ID (computed once per session)."""
    return sourced_environment()


@pytest.fixture(scope='session')
def ros_env_factory(ros_base_env):
    """Factory of per-domain environments for module- or class-scoped fixtures."""
    allocator = DomainIdAllocator()
    yield RosEnvFactory(ros_base_env, allocator)
    allocator.release_all()


@pytest.fixture
def ros_env(ros_env_factory):
    """The env of ``source scripts/env.sh`` with LOCALHOST discovery and this test's domain."""
    env = ros_env_factory.acquire()
    yield env
    ros_env_factory.release(env)


@pytest.hookimpl(tryfirst=True, hookwrapper=True)
def pytest_runtest_makereport(item, call):
    """Remember each phase's report on the item, so fixtures can tell a failure."""
    outcome = yield
    report = outcome.get_result()
    setattr(item, f'rep_{report.when}', report)


@pytest.fixture
def processes(request, tmp_path, ros_base_env):
    """A ProcessGroup logging to tmp_path; all its processes are stopped at teardown.

    Before it starts anything, Fast DDS's shared-memory files left by killed
    processes (earlier tests SIGKILL nodes on purpose) are removed with Fast
    DDS's own ``fastdds shm clean``, which keeps every file a live process holds:
    a participant that reuses a dead one's port may never receive on it.
    """
    try:
        subprocess.run(['fastdds', 'shm', 'clean'], env=ros_base_env, capture_output=True, timeout=30)
    except FileNotFoundError:   # a middleware install without Fast DDS's tools: nothing to clean with
        pass
    group = ProcessGroup(tmp_path / 'logs')
    yield group
    group.stop_all()
    report = getattr(request.node, 'rep_call', None)
    if report is not None and report.failed:
        for name, text in group.logs().items():
            print(f'----- log of {name} -----\n{text[-4000:]}')


def _preload_workspace_libraries(base_env):
    """dlopen the workspace's shared libraries, so their Python extensions load in-process."""
    pending = [library
               for prefix in base_env.get('AMENT_PREFIX_PATH', '').split(os.pathsep)
               if prefix.startswith(str(REPO_ROOT / 'ros2_ws'))
               for library in sorted(Path(prefix, 'lib').glob('*.so'))]
    for _ in range(len(pending)):  # dependency order is unknown: retry what failed
        failed = []
        for library in pending:
            try:
                ctypes.CDLL(str(library), mode=ctypes.RTLD_GLOBAL)
            except OSError:
                failed.append(library)
        if not failed or len(failed) == len(pending):
            return
        pending = failed


@pytest.fixture(scope='session')
def ros_imports(ros_base_env):
    """Make the workspace's Python packages and scripts/ros2cli importable here."""
    entries = [p for p in ros_base_env.get('PYTHONPATH', '').split(os.pathsep) if p]
    entries.append(str(REPO_ROOT / 'scripts' / 'ros2cli'))
    for entry in reversed(entries):
        if entry not in sys.path:
            sys.path.insert(0, entry)
    _preload_workspace_libraries(ros_base_env)
    return ros_base_env


@pytest.fixture(scope='module')
def writer(ros_imports):
    """scripts/write_node_configs.py as a module: its NODES and node_specs (the nodes' declarations)."""
    spec = importlib.util.spec_from_file_location('write_node_configs',
                                                  REPO_ROOT / 'scripts' / 'write_node_configs.py')
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module
