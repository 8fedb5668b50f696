"""The one ``main()`` shape every node of the stack uses.

:func:`run_node` initialises rclpy, builds the node, spins it, and turns the
usual ways a node ends into clean exits:

- a bad parameter (:class:`~lls_control.nodes.parameters.ParameterError`):
  one line ``<node>: <message>`` on stderr and exit status 2, nothing driven;
- Ctrl-C / SIGINT / SIGTERM: the node's ``on_shutdown()`` runs (the bridge
  commands zero torque there) and the process exits 0.

Once the nodes are built the heap is frozen for the garbage collector, and
with ``$LLS_RT_PRIORITY`` set every thread goes to SCHED_FIFO
(:mod:`lls_control.nodes.realtime`).
"""
from __future__ import annotations

import os
import signal
import sys
from typing import Callable, Optional, Sequence

import rclpy
from rclpy.executors import ExternalShutdownException
from rclpy.signals import SignalHandlerOptions

from lls_control.nodes.parameters import ParameterError
from lls_control.nodes.realtime import freeze_heap, priority_from_env, set_fifo_priority


def realtime_threads(node, priority: int) -> None:
    """SCHED_FIFO for every thread of the process; the outcome goes to the node's log."""
    changed, message = set_fifo_priority(priority)
    if changed or 'not permitted' in message:
        node.get_logger().info(message)


def make_executor(kind: str = 'events'):
    """The executor the nodes spin with.

    ``events`` (the default) is rclpy.experimental.EventsExecutor, ``single``
    the SingleThreadedExecutor. Measured side by side on the lockstep graph
    (benchmarks/bench_graph.py): events 0.44x real time, single 0.26x, with
    the same gait. Both are spun with spin_once(timeout) in run_nodes(): with
    these Jazzy wheels EventsExecutor.spin() itself busy-waits at 100 % CPU
    and ignores SIGINT, spin_once() does neither.
    """
    if kind == 'events':
        from rclpy.experimental import EventsExecutor
        return EventsExecutor()
    from rclpy.executors import SingleThreadedExecutor
    return SingleThreadedExecutor()


def run_node(node_factory: Callable[[], 'rclpy.node.Node'], name: str,
             args: Optional[list] = None, executor_kind: Optional[str] = None,
             startup_errors: tuple = ()) -> int:
    """Create the node with node_factory() and spin it until shutdown.

    ``startup_errors``: further exception types that mean "cannot start"
    (a missing serial port, ...): one line on stderr, exit status 1.
    ``executor_kind`` defaults to $LLS_EXECUTOR or 'events' (the benchmark
    sets LLS_EXECUTOR=single to compare executors).
    """
    return run_nodes([node_factory], name, args, executor_kind, startup_errors)


def run_nodes(node_factories: Sequence[Callable[[], 'rclpy.node.Node']], name: str,
              args: Optional[list] = None, executor_kind: Optional[str] = None,
              startup_errors: tuple = ()) -> int:
    """Several nodes in one process and one executor (composition), else as run_node."""
    executor_kind = executor_kind or os.environ.get('LLS_EXECUTOR', 'events')
    try:
        rt_priority = priority_from_env()
    except ValueError as err:
        print(f'{name}: {err}', file=sys.stderr, flush=True)
        return 2
    # Our own signal handling (not rclpy's, which shuts the context down at
    # once): SIGINT and SIGTERM only set a flag that the spin loop checks, so
    # no exception lands inside rclpy's C++ calls and on_shutdown() still has
    # a live context to log and publish with.
    rclpy.init(args=sys.argv if args is None else args,
               signal_handler_options=SignalHandlerOptions.NO)
    stop = []
    signal.signal(signal.SIGINT, lambda *_: stop.append(True))
    signal.signal(signal.SIGTERM, lambda *_: stop.append(True))
    nodes = []
    try:
        executor = make_executor(executor_kind)
        for factory in node_factories:
            nodes.append(factory())
            executor.add_node(nodes[-1])
        freeze_heap()
        if rt_priority is not None:
            realtime_threads(nodes[0], rt_priority)
        profile_dir = os.environ.get('LLS_PROFILE_DIR')
        if profile_dir:  # developer aid: cProfile of the spin loop, one file per process
            import cProfile
            profiler = cProfile.Profile()
            profiler.enable()
        spins = 0
        while not stop and rclpy.ok():
            executor.spin_once(timeout_sec=0.05)
            spins += 1
            if rt_priority is not None and spins == 100:
                realtime_threads(nodes[0], rt_priority)   # threads the middleware started since
        if profile_dir:
            profiler.disable()
            profiler.dump_stats(os.path.join(profile_dir, f'{name}.prof'))
    except ParameterError as err:
        print(f'{name}: {err}', file=sys.stderr, flush=True)
        return 2
    except startup_errors as err:
        print(f'{name}: {err}', file=sys.stderr, flush=True)
        return 1
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        for node in reversed(nodes):
            shutdown = getattr(node, 'on_shutdown', None)
            if shutdown is not None:
                try:
                    shutdown()
                except Exception as err:  # still exit cleanly, but say so
                    print(f'{name}: on_shutdown failed: {err}', file=sys.stderr)
            node.destroy_node()
        if rclpy.ok():
            rclpy.shutdown()
    # A node that ends the run itself (the supervisor) sets exit_code.
    return max([int(getattr(node, 'exit_code', 0) or 0) for node in nodes] + [0])
