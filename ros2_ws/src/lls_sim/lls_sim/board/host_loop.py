"""The standalone closed loop (lls_sim.mujoco_model.runner.ClosedLoop) driving the board over serial.

:class:`SerialRobot` gives a :class:`SerialBackend` the small interface
ClosedLoop expects of RobotSim (sensors, apply_impedance, step, time), so the
same controllers run in one process against the board or its emulator: a
hardware-in-the-loop check of the link and the firmware without the ROS
graph's latency, and the benchmark's light host.
"""
from __future__ import annotations

import time

from lls_control.gait_table import GaitTable
from lls_sim.board.link import LinkParams
from lls_sim.mujoco_model.robot_params import RobotDesign
from lls_sim.mujoco_model.runner import ClosedLoop


class SerialRobot:
    """RobotSim's control interface on top of a SerialBackend (step = wait for the next STATE)."""

    def __init__(self, backend, design: RobotDesign = RobotDesign()):
        self.backend = backend
        self.design = design
        self._sample_time = None

    def reset(self, seed=None, state=None) -> None:
        """The board's robot is where it is (the emulator starts on the gait's touch-down)."""

    def sensors(self):
        reading = self.backend.read()
        self._sample_time = reading.time
        return reading

    def apply_impedance(self, commands) -> None:
        """The commands answer the last sample read (ClosedLoop reads, computes, applies)."""
        self.backend.apply(list(commands), stamp=self._sample_time)

    def step(self, n: int = 1) -> list:
        for _ in range(int(n)):
            self.backend.advance()
        return []

    @property
    def time(self) -> float:
        return self.backend.time


def run_closed_loop(backend, speed: float, duration: float) -> ClosedLoop:
    """Arm the board and run the controllers for ``duration`` wall seconds (or until disarmed)."""
    loop = ClosedLoop(SerialRobot(backend), GaitTable.default().lookup(speed))
    backend.arm()
    start = time.monotonic()
    while time.monotonic() - start < duration and backend.armed and backend.link_up:
        loop.tick()
    return loop


def main(argv=None) -> int:
    """``python -m lls_sim.board.host_loop PORT [--speed V] [--duration S] [--link-timeout S]``: run, print the diagnostics as JSON."""
    import argparse
    import json

    from lls_sim.bridge.backend import BackendError
    from lls_sim.bridge.serial_backend import SerialBackend, SerialParams

    ap = argparse.ArgumentParser(prog='host_loop', description=main.__doc__)
    ap.add_argument('port')
    ap.add_argument('--speed', type=float, default=1.0)
    ap.add_argument('--duration', type=float, default=20.0, help='wall seconds')
    ap.add_argument('--link-timeout', type=float, default=LinkParams().silence_timeout,
                    help='silence until the link is down [s of board time] (the bridge\'s link_timeout)')
    args = ap.parse_args(argv)
    from lls_sim.board.emulator_cli import lock_memory
    lock_memory()
    try:
        backend = SerialBackend(args.port, params=SerialParams(link=LinkParams(silence_timeout=args.link_timeout)))
    except BackendError as err:
        print(f'host_loop: {err}')
        return 1
    try:
        loop = run_closed_loop(backend, args.speed, args.duration)
        result = {'armed': backend.armed, 'link_up': backend.link_up, 'board_fault': backend.board_fault,
                  'events': len(loop.events), 'rtt_ms': [1e3 * backend.rtt.percentile(q) for q in (50, 99)],
                  **backend.diagnostics()}
    finally:
        backend.close()
    print(json.dumps(result))
    return 0 if result['armed'] else 1


if __name__ == '__main__':
    raise SystemExit(main())
