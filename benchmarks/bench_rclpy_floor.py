#!/usr/bin/env python3
"""The middleware floor of the 1 kHz real-time path (prints figures; not a test).

The real-time bridge's tick is: publish /foot_contact and /joint_states, and
wait for the controllers' ImpedanceCommand answers. This benchmark runs that
exchange and nothing else: a 'bridge' process publishes the two messages at
1 kHz (a sleeping pacing thread, like the bridge), N 'controller' processes
answer each JointState with an ImpedanceCommand at once (no control law, no
physics, no contact detector). What it measures is the least any rclpy graph
of this shape can do on this machine with this middleware: the bridge's
sample -> command latency p50 / p99, the share of ticks answered by every
controller before the next tick, and the CPU each process spends per tick.

    python benchmarks/bench_rclpy_floor.py [--seconds 8] [--controllers 2] [--rt-priority 10|off] [--one-process]

DDS stays on loopback (ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST) on domain 97.
"""
from __future__ import annotations

import argparse
import os
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

from process_cpu import cpu_seconds

ROOT = Path(__file__).resolve().parent.parent
DOMAIN = '97'


def _fifo(priority):
    if priority:
        from lls_control.nodes.realtime import set_fifo_priority
        set_fifo_priority(priority)


def _qos():
    from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy
    return QoSProfile(depth=2, reliability=ReliabilityPolicy.BEST_EFFORT, history=HistoryPolicy.KEEP_LAST)


def controller_node(index: int):
    """A controller that answers each JointState at once with an ImpedanceCommand (no control law)."""
    import rclpy
    from sensor_msgs.msg import JointState

    from lls_msgs_py.msg import FootContact, ImpedanceCommand

    node = rclpy.create_node(f'floor_controller_{index}')
    pub = node.create_publisher(ImpedanceCommand, f'/floor/cmd{index}', _qos())
    node.create_subscription(FootContact, '/floor/foot_contact', lambda m: None, _qos())

    def answer(msg):
        cmd = ImpedanceCommand()
        cmd.header.stamp = msg.header.stamp
        cmd.name = ['left_crank', 'right_crank']
        cmd.position, cmd.velocity, cmd.effort = [0.1, 0.2], [23.0, 23.0], [0.0, 0.0]
        cmd.kp, cmd.kd = [0.5, 0.5], [0.01, 0.01]
        pub.publish(cmd)

    node.create_subscription(JointState, '/floor/joint_states', answer, _qos())
    return node


def controller(index: int, seconds: float, priority) -> None:
    import rclpy
    from rclpy.executors import ExternalShutdownException
    from rclpy.experimental import EventsExecutor

    rclpy.init()
    node = controller_node(index)
    executor = EventsExecutor()
    executor.add_node(node)
    _fifo(priority)
    end = time.monotonic() + seconds
    try:
        while time.monotonic() < end:
            executor.spin_once(timeout_sec=0.05)
    except (KeyboardInterrupt, ExternalShutdownException):   # the bridge side is done
        return
    rclpy.shutdown()


class Bridge:
    """Publishes the two tick messages at 1 kHz and times the answers."""

    def __init__(self, controllers: int):
        import rclpy
        from sensor_msgs.msg import JointState

        from lls_msgs_py.msg import FootContact, ImpedanceCommand

        self.JointState, self.FootContact = JointState, FootContact
        self.node = rclpy.create_node('floor_bridge')
        self.pub_fc = self.node.create_publisher(FootContact, '/floor/foot_contact', _qos())
        self.pub_js = self.node.create_publisher(JointState, '/floor/joint_states', _qos())
        for i in range(controllers):
            self.node.create_subscription(ImpedanceCommand, f'/floor/cmd{i}', self.on_command, _qos())
        self.controllers = controllers
        self.lock = threading.Lock()
        self.sent, self.answers, self.latency = {}, {}, []
        self.running = True

    def on_command(self, msg) -> None:
        now = time.monotonic()
        key = msg.header.stamp.sec * 1_000_000_000 + msg.header.stamp.nanosec
        with self.lock:
            if key in self.sent:
                self.latency.append(now - self.sent[key][0])
                self.answers[key] = self.answers.get(key, 0) + 1
                if self.answers[key] == self.controllers:
                    self.sent[key][1] = now

    def pace(self, priority) -> None:
        _fifo(priority)
        next_t, self.k = time.monotonic(), 0
        while self.running:
            next_t += 0.001
            delay = next_t - time.monotonic()
            if delay > 0.0:
                time.sleep(delay)
            self.publish_tick()

    def publish_tick(self) -> None:
        """One tick: FootContact and JointState with the tick's stamp."""
        self.k += 1
        k = self.k
        fc = self.FootContact(left=True, right=False)
        fc.header.stamp.sec, fc.header.stamp.nanosec = divmod(k * 1_000_000, 1_000_000_000)
        js = self.JointState(name=['left_hip', 'left_crank', 'right_hip', 'right_crank'],
                             position=[0.1] * 4, velocity=[0.2] * 4, effort=[0.3] * 4)
        js.header.stamp = fc.header.stamp
        with self.lock:
            self.sent[k * 1_000_000] = [time.monotonic(), None]
        self.pub_fc.publish(fc)
        self.pub_js.publish(js)

    def on_time_share(self) -> float:
        """Ticks whose answers all came within 1 ms of the tick's publication."""
        ok = sum(1 for sent, done in self.sent.values() if done is not None and done - sent < 1e-3)
        return ok / max(len(self.sent), 1)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    ap.add_argument('--seconds', type=float, default=8.0)
    ap.add_argument('--controllers', type=int, default=2)
    ap.add_argument('--rt-priority', default='10', help='SCHED_FIFO priority of every process, or off')
    ap.add_argument('--one-process', action='store_true',
                    help='the controllers as nodes in the bridge process, one executor, paced by its '
                         'steady-clock timer (as `ros2 run lls_sim graph`)')
    ap.add_argument('--role', default='bridge', help=argparse.SUPPRESS)
    ap.add_argument('--index', type=int, default=0, help=argparse.SUPPRESS)
    ap.add_argument('--smoke', action='store_true', help='a short run: the script runs and prints its figures (the suite runs it; the figures mean nothing)')
    args = ap.parse_args()
    if args.smoke:
        args.seconds = 1.0
    priority = None if args.rt_priority == 'off' else int(args.rt_priority)
    if args.role == 'controller':
        controller(args.index, args.seconds, priority)
        return 0
    os.environ.update(ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST', ROS_DOMAIN_ID=DOMAIN)
    children = [] if args.one_process else [
        subprocess.Popen([sys.executable, __file__, '--role', 'controller', '--index', str(i),
                          '--seconds', str(args.seconds + 8), '--rt-priority', args.rt_priority])
        for i in range(args.controllers)]
    import rclpy
    from rclpy.experimental import EventsExecutor
    try:
        rclpy.init()
        bridge = Bridge(args.controllers)
        executor = EventsExecutor()
        executor.add_node(bridge.node)
        if args.one_process:
            for i in range(args.controllers):
                executor.add_node(controller_node(i))
        deadline = time.monotonic() + 20
        while bridge.pub_js.get_subscription_count() < args.controllers and time.monotonic() < deadline:
            executor.spin_once(timeout_sec=0.05)
        settle = time.monotonic() + 1.0
        while time.monotonic() < settle:
            executor.spin_once(timeout_sec=0.05)
        _fifo(priority)
        if args.one_process:
            from rclpy.clock import Clock, ClockType
            bridge.k = 0
            timer = bridge.node.create_timer(0.001, bridge.publish_tick, clock=Clock(clock_type=ClockType.STEADY_TIME))
        else:
            pacer = threading.Thread(target=bridge.pace, args=(priority,))
            pacer.start()
        pids = [os.getpid()] + [c.pid for c in children]
        cpu0, start = [cpu_seconds(pid) for pid in pids], time.monotonic()
        end = start + args.seconds
        while time.monotonic() < end:
            executor.spin_once(timeout_sec=0.05)
        cpu = [(cpu_seconds(pid) - c0) / (time.monotonic() - start) for pid, c0 in zip(pids, cpu0)]
        bridge.running = False
        if args.one_process:
            timer.cancel()
        else:
            pacer.join()
        settle = time.monotonic() + 0.2
        while time.monotonic() < settle:
            executor.spin_once(timeout_sec=0.05)
        lat = sorted(bridge.latency)
        if not lat:
            print('no answers: the controllers never matched')
            return 1
        prio = f'SCHED_FIFO {priority}' if priority else 'normal priority'
        layout = (f'{args.controllers} controller node(s) in the bridge process' if args.one_process
                  else f'{args.controllers} controller process(es)')
        print(f'rclpy floor, {layout}, {prio}, {os.cpu_count()} cores, '
              f'load {os.getloadavg()[0]:.1f}: {len(bridge.sent)} ticks; sample->command latency '
              f'p50 {lat[len(lat) // 2] * 1e3:.3f} ms, p99 {lat[int(0.99 * len(lat))] * 1e3:.3f} ms; '
              f'ticks answered by all within 1 ms {100 * bridge.on_time_share():.2f}%')
        # CPU of each process [ms per 1 ms tick]: what this shape of exchange costs in rclpy alone.
        print(f'  CPU per tick: bridge process {cpu[0]:.2f} ms'
              + ''.join(f', controller {i} {c:.2f} ms' for i, c in enumerate(cpu[1:]))
              + ' (publish /foot_contact + /joint_states, take the answers'
              + ('; the controllers\' takes and answers in the same process)' if args.one_process else ')'))
        rclpy.shutdown()
    finally:
        for child in children:
            child.send_signal(signal.SIGINT)
            child.wait(timeout=20)
    return 0


if __name__ == '__main__':
    sys.exit(main())
