"""The bridge's pure core: backends (MuJoCo, serial board) and command supervision.

The rclpy node (lls_sim.nodes.bridge) only wires topics, services and timers
to these classes.
"""
