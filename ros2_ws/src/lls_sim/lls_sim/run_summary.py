"""The end-of-run summary of the node graph (printed by the supervisor node).

Built from what the graph publishes: the gait events (``/gait_events``) and
the sim's ground truth (``/ground_truth/odom``), through the same per-step
metrics as the standalone runner (:mod:`lls_sim.mujoco_model.metrics`), plus
the bridge's tick counters from ``/diagnostics``.
"""
from __future__ import annotations

import math
from dataclasses import asdict, dataclass
from types import SimpleNamespace
from typing import Optional, Sequence

import numpy as np

from lls_control.contact_events import EventKind
from lls_sim.mujoco_model.metrics import step_metrics


@dataclass(frozen=True)
class RunSummary:
    """What a user wants to know after a run (SI units, angles in rad)."""

    sim_time: float             # robot time run [s]
    wall_time: float            # wall time [s]
    real_time_factor: float
    steps: int                  # complete stances
    strides: int                # complete left + right pairs
    commanded_speed: float      # [m/s] (last command)
    mean_speed: float           # net COM displacement / time over the steady part [m/s]
    speed_error: float          # (mean - commanded) / commanded
    stride_frequency: float     # [Hz]
    heading_drift: float        # change of the direction of travel, first to last strides [rad]
    heading_drift_rate: float   # [rad/s]
    periods: int                # servo periods stepped (bridge; simulation)
    periods_late: int           # real time: periods stepped after their deadline (bridge)
    plans_late: int             # stances or swings that began before their plan came (servo)
    plans_rejected: int         # plans the servo refused (servo)
    #: The leg odometry's mean speed over the same stances [m/s] (/odom: what the robot itself knows;
    #: the only speed figure on the hardware, where there is no ground truth).
    odometry_speed: float = float('nan')
    #: Robot time [s] from which the speed figures are measured when the command changed during the run
    #: (``settle_strides`` after the change); None: the whole run after the start transient.
    measured_from: Optional[float] = None
    #: The yaw rate commanded last [rad/s] and the mean yaw rate over the stances measured [rad/s], from
    #: ground truth where there is one, else from the leg odometry's heading (/odom); None when no yaw
    #: rate was commanded (a straight run). Turning, the mean speed is along the arc.
    commanded_yaw_rate: Optional[float] = None
    mean_yaw_rate: Optional[float] = None
    yaw_rate_source: str = ''
    #: False on the robot (no /ground_truth): the speed and the heading drift printed are the odometry's
    ground_truth: bool = True

    def as_dict(self) -> dict:
        return asdict(self)

    def _window(self) -> str:
        what = 'speed' if self.commanded_yaw_rate is None else 'command'
        return '' if self.measured_from is None else f'; from t={self.measured_from:.1f} s, after the {what} step'

    def _speed_lines(self) -> list:
        if not self.ground_truth:     # the robot: what it knows of itself, and no NaN
            err = self.odometry_speed / self.commanded_speed - 1.0 if self.commanded_speed else float('nan')
            return [f'mean speed        {self.odometry_speed:8.3f} m/s (the leg odometry, /odom: no ground truth on '
                    f'the robot; commanded {self.commanded_speed:.3f}, {100 * err:+.1f}%{self._window()})']
        return [f'mean speed        {self.mean_speed:8.3f} m/s (commanded {self.commanded_speed:.3f}, '
                f'{100 * self.speed_error:+.1f}%{self._window()})',
                f'odometry speed    {self.odometry_speed:8.3f} m/s (the leg odometry, /odom)']

    def text(self) -> str:
        return '\n'.join([
            '==== summary',
            f'robot time        {self.sim_time:8.2f} s   (wall {self.wall_time:.2f} s, '
            f'real-time factor {self.real_time_factor:.2f})',
            f'strides           {self.strides:8d}     ({self.steps} steps)',
            *self._speed_lines(),
            f'stride frequency  {self.stride_frequency:8.3f} Hz',
            f'heading drift     {math.degrees(self.heading_drift):8.2f} deg '
            f'({math.degrees(self.heading_drift_rate):.3f} deg/s' + ('' if self.ground_truth else
                                                                    ', the leg odometry\'s') + ')',
            f'servo periods     {self.periods:8d}     ({self.periods_late} late in real time)',
            f'plans             {self.plans_late:8d} late, {self.plans_rejected} refused by the servo',
        ] + ([] if self.commanded_yaw_rate is None else [
            f'mean yaw rate     {self.mean_yaw_rate:+8.3f} rad/s (commanded {self.commanded_yaw_rate:+.3f}, '
            f'{100 * (self.mean_yaw_rate / self.commanded_yaw_rate - 1) if self.commanded_yaw_rate else 0.0:+.1f}%'
            f', {self.yaw_rate_source})']))


def cut_at_duration(robot_time: float, wall_time: float, duration: float) -> tuple:
    """(robot time, wall time) of a run ended ``robot_time`` s after arming, cut at ``duration``.

    The supervisor checks the robot's clock every 50 ms of wall time, so a run goes on past its
    duration for a while; the wall time of the duration alone is taken at the real-time factor
    measured over the whole run (clipping only the robot time would understate that factor by
    up to 50 ms of wall time: 5 % of a 1 s lockstep run).
    """
    if robot_time <= duration or robot_time <= 0.0:
        return robot_time, wall_time
    return duration, wall_time * duration / robot_time


def summarise(events: Sequence, log: dict, commanded_speed: float, wall_time: float,
              sim_time: float, periods: int = 0, periods_late: int = 0, plans_late: int = 0,
              plans_rejected: int = 0,
              skip_strides: int = 2, odometry: Sequence = (), command_changed: Optional[float] = None,
              settle_strides: int = 10, start_time: float = 0.0, commanded_yaw_rate: float = 0.0,
              yaw_rate_changed: Optional[float] = None, along_path: bool = False) -> RunSummary:
    """Summary of a run from its LegEvents and ground-truth log (t, x, y, vx, vy, yaw, yaw_rate arrays).

    The first ``skip_strides`` strides (the start transient) are left out of
    the speed, frequency and drift figures. ``odometry``: the leg odometry's
    poses, (t, x, y) at each stance's lift-off (/odom). ``command_changed``: the
    robot time [s] the speed command last changed, if it did; the speed and
    stride-frequency figures are then those of the stances from
    ``settle_strides`` after it (the speed-step bar, docs/speed_range.md), so
    that they compare with the command in force. ``start_time``: the robot
    time of the run's start (``measured_from`` is counted from it).
    ``commanded_yaw_rate`` [rad/s] (non-zero: a turning run) and ``yaw_rate_changed`` (the robot time it
    was last changed) likewise: the figures are then of the stances ``settle_strides`` after the later of
    the two changes, the speed along the arc, and the mean yaw rate is given; ``odometry`` poses are then
    (t, x, y, yaw). ``along_path``: the speed along the path even without a yaw rate commanded (a course).
    """
    steps = step_metrics(SimpleNamespace(log=log, events=list(events)))
    steady = _after(steps, 2 * skip_strides)
    window, odometry_skip, measured_from = steady, 4 * skip_strides, None
    turning = commanded_yaw_rate != 0.0
    curved = turning or along_path
    changed = max((c for c in (command_changed, yaw_rate_changed) if c is not None), default=None)
    if changed is not None:
        window = _after([s for s in steps if s.t_td > changed], 2 * settle_strides)
        odometry = [o for o in odometry if o[0] > changed]
        odometry_skip = 2 * settle_strides        # one pose per stance
        measured_from = window[0].t_td - start_time if window else None
    mean_speed, stride_frequency = _mean_speed(log, window, curved), _stride_frequency(window)
    drift, drift_rate = _drift(log, steady)
    n_steps = len(steps)
    truth = len(log.get('t', ())) > 0
    if not truth:
        # No ground truth (the robot): steps and stride frequency from the events alone, the drift from
        # the odometry's poses.
        n_steps, stride_frequency = event_gait(events, skip_strides)
        drift, drift_rate = odometry_drift(odometry, odometry_skip)
    err = (mean_speed - commanded_speed) / commanded_speed if commanded_speed else float('nan')
    return RunSummary(
        sim_time=sim_time, wall_time=wall_time,
        real_time_factor=sim_time / wall_time if wall_time > 0 else float('nan'),
        steps=n_steps, strides=n_steps // 2, commanded_speed=commanded_speed,
        mean_speed=mean_speed, speed_error=err, stride_frequency=stride_frequency,
        heading_drift=drift, heading_drift_rate=drift_rate, periods=periods, periods_late=periods_late,
        plans_late=plans_late, plans_rejected=plans_rejected,
        odometry_speed=odometry_speed(odometry, odometry_skip),
        measured_from=measured_from, ground_truth=truth, **_yaw_rate_figures(log, window, odometry, odometry_skip, commanded_yaw_rate,
                                                         turning))


def _yaw_rate_figures(log: dict, stances: list, odometry: Sequence, skip: int, commanded: float,
                      turning: bool) -> dict:
    """The summary's yaw-rate fields: none for a straight run; else the mean yaw rate over ``stances``
    from ground truth, or from the odometry's poses (t, x, y, yaw) where there is none."""
    if not turning:
        return {}
    if len(log.get('t', ())) and len(stances) >= 4:
        rate, source = yaw_rate_between(log, stances[0].t_td, stances[-1].t_lo), 'ground truth'
    else:
        rate, source = odometry_yaw_rate(odometry, skip), 'the leg odometry, /odom'
    return dict(commanded_yaw_rate=commanded, mean_yaw_rate=rate, yaw_rate_source=source)


def yaw_rate_between(log: dict, t0: float, t1: float) -> float:
    """The body's mean yaw rate between two times of the log [rad/s] (its yaw unwrapped)."""
    i0 = int(np.searchsorted(log['t'], t0))
    i1 = min(int(np.searchsorted(log['t'], t1)), len(log['t']) - 1)
    yaw = np.unwrap(np.asarray(log['yaw'][i0:i1 + 1], float))
    dt = log['t'][i1] - log['t'][i0]
    return float(yaw[-1] - yaw[0]) / dt if dt > 0 and len(yaw) else float('nan')


def odometry_yaw_rate(poses: Sequence, skip: int) -> float:
    """Heading change / time along the odometry's poses (t, x, y, yaw), after the first ``skip``."""
    poses = [p for p in list(poses)[skip:] if len(p) >= 4]
    if len(poses) < 3:
        return float('nan')
    yaw = np.unwrap([p[3] for p in poses])
    return float(yaw[-1] - yaw[0]) / (poses[-1][0] - poses[0][0])


def _after(steps: list, skip: int) -> list:
    """``steps`` without the first ``skip`` (all of them if fewer than ``skip`` + 4 remain)."""
    return steps[skip:] if len(steps) > skip + 4 else steps


def _mean_speed(log: dict, stances: list, turning: bool = False) -> float:
    """Net COM displacement / time from the first stance's touch-down to the last one's lift-off [m/s];
    turning, along the path (:func:`path_speed`)."""
    if len(stances) < 4:
        return float('nan')
    if turning:
        return path_speed(log, [s.t_td for s in stances[::2]])
    speed = speed_between(log, stances[0].t_td, stances[-1].t_lo)
    return float('nan') if speed is None else speed


def path_speed(log: dict, strides: Sequence[float]) -> float:
    """Path length / time over the strides that start at ``strides`` [s] (touch-downs of one leg): each
    stride's chord times (psi / 2) / sin(psi / 2), psi the yaw it turned (a steady turn's path is a
    circle, and the chords between one leg's touch-downs skip the stride's own sway)."""
    if len(strides) < 2 or len(log.get('t', ())) < 2:
        return float('nan')
    t = np.asarray(strides, float)
    x, y = np.interp(t, log['t'], log['x']), np.interp(t, log['t'], log['y'])
    yaw = np.interp(t, log['t'], np.unwrap(np.asarray(log['yaw'], float)))
    half = 0.5 * np.abs(np.diff(yaw))
    arc = np.where(half > 1e-9, half / np.sin(np.maximum(half, 1e-9)), 1.0)
    return float(np.sum(np.hypot(np.diff(x), np.diff(y)) * arc)) / (t[-1] - t[0])


def _stride_frequency(stances: list) -> float:
    periods = [s.stride_period for s in stances if math.isfinite(s.stride_period)]
    return 1.0 / float(np.mean(periods)) if len(stances) >= 4 and periods else float('nan')


def _drift(log: dict, stances: list) -> tuple:
    """(change of the course from the first 4 to the last 4 stances [rad], its rate [rad/s])."""
    if len(stances) < 4:
        return float('nan'), float('nan')
    k = min(4, len(stances) // 2)
    first = _course(log, stances[0].t_td, stances[k - 1].t_lo)
    last = _course(log, stances[-k].t_td, stances[-1].t_lo)
    drift = (last - first + math.pi) % (2 * math.pi) - math.pi
    return drift, drift / max(stances[-1].t_lo - stances[0].t_td, 1e-9)


def odometry_caught_up(events: Sequence, poses: Sequence, end: float) -> bool:
    """Whether the leg odometry's poses (t, ...), one per stance stamped at its lift-off, reach the
    last lift-off among ``events`` (LegEvents) at or before ``end`` [s] (no lift-off yet: True)."""
    lift_offs = [e.time for e in events if e.kind == EventKind.LIFTOFF and e.time <= end + 1e-9]
    if not lift_offs:
        return True
    return any(pose[0] >= lift_offs[-1] - 1e-9 for pose in poses)


def bridge_caught_up(diagnostics: dict, end: float) -> bool:
    """Whether the bridge's latest /diagnostics values (its ``time``: the robot's clock when it sent
    them) cover the run to ``end`` [s], so that its counters (periods, plans late) are the whole run's."""
    try:
        return float(diagnostics.get('time', '-inf')) >= end - 1e-9
    except ValueError:
        return False


def odometry_speed(poses: Sequence, skip: int) -> float:
    """Distance / time along the odometry's poses (t, x, y), one per stance, after the first ``skip``."""
    poses = list(poses)[skip:]
    if len(poses) < 3:
        return float('nan')
    dist = sum(math.hypot(b[1] - a[1], b[2] - a[2]) for a, b in zip(poses, poses[1:]))
    return dist / (poses[-1][0] - poses[0][0])


def odometry_drift(poses: Sequence, skip: int) -> tuple:
    """(change of the course [rad], its rate [rad/s]) along the odometry's poses (t, x, y, ...), one per
    stance, after the first ``skip``: the direction of the first 4 stances' displacement against the last 4's."""
    poses = list(poses)[skip:]
    if len(poses) < 8:
        return float('nan'), float('nan')

    def course(a, b):
        return math.atan2(b[2] - a[2], b[1] - a[1])

    drift = (course(poses[-5], poses[-1]) - course(poses[0], poses[4]) + math.pi) % (2 * math.pi) - math.pi
    return drift, drift / max(poses[-1][0] - poses[0][0], 1e-9)


def event_gait(events: Sequence, skip_strides: int = 2) -> tuple:
    """(complete stances, stride frequency [Hz]) from gait events alone (no ground truth).

    A stance is complete when its touch-down and lift-off (same step index)
    were both seen; the stride frequency is the inverse of the mean time
    between touch-downs of the same leg, after the first ``skip_strides``.
    """
    td = {e.step_index: e for e in events if e.kind == EventKind.TOUCHDOWN}
    complete = sum(1 for e in events if e.kind == EventKind.LIFTOFF and e.step_index in td)
    periods = [td[n].time - td[n - 2].time for n in sorted(td) if n - 2 in td and n > 2 * skip_strides]
    return complete, (1.0 / float(np.mean(periods)) if periods else float('nan'))


def _course(log: dict, t0: float, t1: float) -> float:
    """Direction of the COM displacement between t0 and t1, CCW from world +x [rad]."""
    i0 = int(np.searchsorted(log['t'], t0))
    i1 = min(int(np.searchsorted(log['t'], t1)), len(log['t']) - 1)
    return math.atan2(log['y'][i1] - log['y'][i0], log['x'][i1] - log['x'][i0])


def speed_between(log: dict, t0: float, t1: float) -> Optional[float]:
    """Mean speed (net displacement / time) between two times of the log [m/s]."""
    i0 = int(np.searchsorted(log['t'], t0))
    i1 = min(int(np.searchsorted(log['t'], t1)), len(log['t']) - 1)
    dt = log['t'][i1] - log['t'][i0]
    if dt <= 0:
        return None
    return math.hypot(log['x'][i1] - log['x'][i0], log['y'][i1] - log['y'][i0]) / dt


@dataclass(frozen=True)
class CourseClosure:
    """Where a course run ended against where it started and where the robot's odometry thought it was [m]."""

    path_length: float
    closure: float          # |ground truth at the end - the start| (the odometry's origin, by ground truth)
    odometry_error: float   # |ground truth at the end - the odometry's end pose, in the world|

    def text(self) -> str:
        return (f'course            {self.closure:8.3f} m from its start by ground truth '
                f'({100 * self.closure / self.path_length:.1f} % of the {self.path_length:.2f} m path); '
                f'the odometry {self.odometry_error:.3f} m off at the end')


def course_closure(log: dict, odometry: Sequence, path_length: float, end: Optional[tuple] = None) -> CourseClosure:
    """The course's closure from the ground-truth log (t, x, y, yaw) and the odometry's poses (t, x, y, yaw):
    the odometry's frame is put in the world by ground truth at its first pose (its origin is the start of
    the path); ``end`` is the odometry's pose where the course ended (default: the last pose)."""
    t = np.asarray(log['t'], float)
    yaw_gt = np.unwrap(np.asarray(log['yaw'], float))
    first, last = odometry[0], (end if end is not None else odometry[-1])

    def truth(time):
        return np.array([np.interp(time, t, log['x']), np.interp(time, t, log['y'])]), np.interp(time, t, yaw_gt)

    p0, psi0 = truth(first[0])
    rot = psi0 - first[3]
    c, s_ = math.cos(rot), math.sin(rot)

    def world(x, y):
        return np.array([c * x - s_ * y, s_ * x + c * y])

    origin = p0 - world(first[1], first[2])
    end, _ = truth(last[0])
    return CourseClosure(path_length, float(np.linalg.norm(end - origin)),
                         float(np.linalg.norm(end - (origin + world(last[1], last[2])))))
