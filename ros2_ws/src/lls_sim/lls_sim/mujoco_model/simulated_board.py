"""The MuJoCo robot in real time as a board of its own: the servo and the physics in a child process.

On the robot the 1 kHz servo runs on the motor board's own processor. In a
real-time simulation :class:`SimulatedBoardBackend` gives it one too: a
child process (``multiprocessing``, spawned) runs the same
:class:`~lls_sim.mujoco_model.mujoco_backend.MujocoBackend` (GaitServo beside the
physics), paced to the wall clock by a :class:`RealtimePacer`, and talks to
the bridge over a pipe: plans, arm and disarm in; samples, contact events,
refusals, ground truth and its counters out, every 10 ms and at each event.
Measured before this, with the physics in a thread of the bridge's process:
it shared the GIL with the ROS executor and stepped 57 % of the periods on
time in the graph (99 % with no ROS beside it); docs/node_graph.md. Like the
board emulator it runs at SCHED_FIFO where the user may (``priority``): at
normal scheduling beside the six ROS processes of the graph on 2 cores it
stepped 97 % of its periods on time.

The child ends when the bridge says stop, or when the bridge is gone (its
end of the pipe closes: a killed bridge takes its board with it, as the
board's watchdog would stop the motors).
"""
from __future__ import annotations

import ctypes
import gc
import multiprocessing
import select
import time
from dataclasses import dataclass
from typing import Optional

from lls_control.leg_plans import Plan
import numpy as np

from lls_sim.bridge.backend import Backend, BackendError, BackendUpdate, SensorSample

#: How long the parent waits for the child's first sample (spawning imports MuJoCo) [s].
START_TIMEOUT = 60.0


@dataclass(frozen=True)
class SimulatedBoardParams:
    """speed [m/s] and seed of the MuJoCo backend; sample_decimation: a sample every N periods;
    period [s]; report_period [s]: how often the child sends what came; priority: see below;
    truth_decimation: the ground truth with every N-th sample; incline, heading [rad]: the plane."""

    speed: float = 1.0
    seed: int = 0
    sample_decimation: int = 5
    period: float = 0.001
    report_period: float = 0.01
    #: SCHED_FIFO priority where allowed (0: normal scheduling): the board has a processor of its own,
    #: as the board emulator of the hardware-in-the-loop rig, at the same priority.
    priority: int = 20
    truth_decimation: int = 1
    #: the running plane's incline and heading [rad] (lls_sim.mujoco_model.robot_params.TerrainParams)
    incline: float = 0.0
    heading: float = 0.0
    #: the climbing design's feedback (lls_control.climb_feedback, as a dict: it crosses to the child
    #: process), or None
    climb: Optional[dict] = None


def serve(conn, params: SimulatedBoardParams) -> None:
    """The child: build the backend, then step it in real time while armed; report over ``conn``."""
    from lls_control.climb_feedback import ClimbFeedback
    from lls_sim.mujoco_model.mujoco_backend import MujocoBackend
    from lls_sim.bridge.realtime_pacer import RealtimePacer
    from lls_sim.mujoco_model.robot_params import TerrainParams

    from lls_sim.realtime_priority import set_priority

    name_os_thread('lls_sim_physics')
    scheduling = set_priority(params.priority)
    try:
        climb = None if params.climb is None else ClimbFeedback.from_dict(params.climb)
        backend = MujocoBackend(params.speed, params.seed, sample_decimation=params.sample_decimation,
                                truth_decimation=params.truth_decimation,
                                terrain=TerrainParams(params.incline, params.heading), climb=climb)
    except Exception as err:          # noqa: BLE001 (reported to the parent, which raises it)
        conn.send(('error', f'{type(err).__name__}: {err}'))
        return
    pacer = RealtimePacer(params.period)
    gc.freeze()                       # the model and the servo: never scanned by a collection again
    conn.send(('update', _wire(backend.poll()), dict(_counters(backend, pacer), board_scheduling=scheduling)))
    last_report = time.monotonic()
    while True:
        try:
            while conn.poll():
                if not _handle(conn.recv(), backend, pacer):
                    return
        except (EOFError, OSError):
            return                    # the bridge is gone
        now = time.monotonic()
        events = False
        if backend.armed:
            for _ in range(pacer.due(now)):
                events = bool(backend.begin_period()) or events
                backend.end_period()
        if events or now - last_report >= params.report_period:
            try:
                conn.send(('update', _wire(backend.poll()), _counters(backend, pacer)))
            except (BrokenPipeError, OSError):
                return
            last_report = now
        wake = pacer.next_wake() if backend.armed else now + params.period
        pause = wake - time.monotonic()
        if pause > 0.0:
            # select() takes microseconds (Connection.poll rounds up to whole milliseconds: every
            # wake-up then came a period late); it wakes at once for a plan.
            select.select([conn], [], [], pause)


def _wire(update: BackendUpdate) -> tuple:
    """An update in plain Python values: pickling numpy arrays and nested dataclasses cost 0.4 ms a send."""
    samples = tuple((s.time, s.position.tolist(), s.velocity.tolist(),
                     None if s.effort is None else s.effort.tolist(), s.contacts['left'], s.contacts['right'],
                     s.step_index, s.yaw_rate) for s in update.samples)
    return samples, update.events, update.refusals, update.truths


def _unwire(wire: tuple) -> BackendUpdate:
    samples, events, refusals, truths = wire
    return BackendUpdate(tuple(SensorSample(t, np.array(p), np.array(v), None if e is None else np.array(e),
                                            {'left': cl, 'right': cr}, step, yaw_rate)
                               for t, p, v, e, cl, cr, step, yaw_rate in samples), events, refusals, truths)


def _handle(msg, backend, pacer) -> bool:
    kind = msg[0]
    if kind == 'plan':
        backend.load_plan(msg[1])
    elif kind == 'arm':
        backend.arm()
        pacer.restart(time.monotonic())
    elif kind == 'disarm':
        backend.disarm()
    elif kind == 'stop':
        backend.disarm()
        return False
    return True


def _counters(backend, pacer) -> dict:
    out = {k: str(v) for k, v in backend.health().items()}
    out.update(periods=str(pacer.stepped), periods_late=str(pacer.late), periods_skipped=str(pacer.skipped),
               board_process='alive')
    return out


def name_os_thread(name: str) -> None:
    """Give the calling thread its name in the OS too (top -H, /proc/<pid>/task/*/comm; Linux only)."""
    try:
        ctypes.CDLL(None).prctl(15, name.encode()[:15], 0, 0, 0)      # PR_SET_NAME
    except (OSError, AttributeError):
        pass


class SimulatedBoardBackend(Backend):
    """The bridge's side of the child process (Backend interface; the child paces itself)."""

    simulated = True

    def __init__(self, params: SimulatedBoardParams = SimulatedBoardParams()):
        ctx = multiprocessing.get_context('spawn')
        self._conn, child = ctx.Pipe()
        self._proc = ctx.Process(target=serve, args=(child, params), name='lls_sim_board', daemon=True)
        self._proc.start()
        child.close()
        self._armed = False
        self._latest = None
        self._counters: dict = {}
        self._pending = []
        self._time = 0.0
        self.scheduling = ''
        if not self._conn.poll(START_TIMEOUT):
            self.close()
            raise BackendError(f'the simulated board did not start within {START_TIMEOUT:g} s')
        self._receive()
        if self._latest is None:
            raise BackendError('the simulated board failed to start')

    def _receive(self) -> None:
        try:
            while self._conn.poll():
                msg = self._conn.recv()
                if msg[0] == 'error':
                    raise BackendError(f'the simulated board failed: {msg[1]}')
                _, wire, counters = msg
                update = _unwire(wire)
                self._pending.append(update)
                if update.samples:
                    self._latest = update.samples[-1]
                    self._time = self._latest.time
                self._counters = counters
                self.scheduling = counters.get('board_scheduling', getattr(self, 'scheduling', ''))
        except (EOFError, OSError):
            pass

    def _send(self, *msg) -> None:
        try:
            self._conn.send(msg)
        except (BrokenPipeError, OSError):
            pass                       # the child is gone: link_up says so

    @property
    def pid(self) -> int:
        return self._proc.pid

    @property
    def time(self) -> float:
        return self._time

    def load_plan(self, plan: Plan) -> None:
        self._send('plan', plan)

    def poll(self) -> BackendUpdate:
        self._receive()
        updates, self._pending = self._pending, []
        return BackendUpdate(tuple(s for u in updates for s in u.samples),
                             tuple(e for u in updates for e in u.events),
                             tuple(r for u in updates for r in u.refusals),
                             tuple(t for u in updates for t in u.truths))

    def latest(self):
        return self._latest

    def arm(self) -> None:
        self._send('arm')
        self._armed = True

    def disarm(self) -> None:
        self._send('disarm')
        self._armed = False

    @property
    def armed(self) -> bool:
        return self._armed

    @property
    def link_up(self) -> bool:
        return self._proc.is_alive()

    @property
    def fault(self) -> str:
        return '' if self._proc.is_alive() else f'the simulated board process ended (exit {self._proc.exitcode})'

    def health(self) -> dict:
        out = dict(self._counters)
        if not self._proc.is_alive():
            out['board_process'] = f'ended (exit {self._proc.exitcode})'
        return out

    def close(self) -> None:
        self._send('stop')
        self._proc.join(timeout=5.0)
        if self._proc.is_alive():
            self._proc.terminate()
            self._proc.join(timeout=5.0)
        self._conn.close()
