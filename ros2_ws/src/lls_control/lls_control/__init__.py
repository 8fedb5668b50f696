"""Controllers of the LLS runner: pure-Python control laws (no rclpy here).

The rclpy nodes live in :mod:`lls_control.nodes`; everything else in this
package is plain numpy and is shared by the analysis, the standalone
simulation and the nodes.
"""
