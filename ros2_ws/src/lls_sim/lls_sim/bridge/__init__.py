"""The host's side: the bridge's pure core, the backends' interface and the board's serial session.

The rclpy node (lls_sim.nodes.bridge) only wires topics, services and timers
to these classes. :mod:`.host_session`, :mod:`.link` and :mod:`.board_clock`
are the host's end of the serial link (they speak :mod:`lls_sim.board`'s
protocol); :mod:`.serial_backend` puts them behind the backends' interface.
"""
