"""The one ``main()`` shape every node of the stack uses.

:func:`run_node` initialises rclpy, builds the node, spins it, and turns the
usual ways a node ends into clean exits:

- a bad parameter (:class:`~lls_control.nodes.parameters.ParameterError`):
  one line ``<node>: <message>`` on stderr and exit status 2, nothing driven;
- Ctrl-C / SIGINT / SIGTERM: the node's ``on_shutdown()`` runs (the bridge
  commands zero torque there) and the process exits 0.
"""
from __future__ import annotations

import signal
import sys
from typing import Callable, Optional

import rclpy
from rclpy.executors import ExternalShutdownException

from lls_control.nodes.parameters import ParameterError


def make_executor(kind: str = 'events'):
    """The executor the nodes spin with.

    ``events`` is rclpy's EventsExecutor (lower per-callback overhead; see
    benchmarks/bench_graph.py for the comparison), ``single`` the default
    SingleThreadedExecutor.
    """
    if kind == 'events':
        from rclpy.experimental import EventsExecutor
        return EventsExecutor()
    from rclpy.executors import SingleThreadedExecutor
    return SingleThreadedExecutor()


def run_node(node_factory: Callable[[], 'rclpy.node.Node'], name: str,
             args: Optional[list] = None, executor_kind: str = 'events') -> int:
    """Create the node with node_factory() and spin it until shutdown."""
    rclpy.init(args=sys.argv if args is None else args)
    node = None
    # SIGTERM behaves like Ctrl-C: the orchestrator stops nodes with either.
    signal.signal(signal.SIGTERM, lambda *_: (_ for _ in ()).throw(KeyboardInterrupt()))
    try:
        node = node_factory()
        executor = make_executor(executor_kind)
        executor.add_node(node)
        executor.spin()
    except ParameterError as err:
        print(f'{name}: {err}', file=sys.stderr, flush=True)
        return 2
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        if node is not None:
            shutdown = getattr(node, 'on_shutdown', None)
            if shutdown is not None:
                try:
                    shutdown()
                except Exception as err:  # still exit cleanly, but say so
                    print(f'{name}: on_shutdown failed: {err}', file=sys.stderr)
            node.destroy_node()
        if rclpy.ok():
            rclpy.shutdown()
    return 0
