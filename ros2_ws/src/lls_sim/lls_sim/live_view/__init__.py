"""A live view of the graph in the Foxglove app, with no ROS on the viewer's side.

:mod:`.foxglove_channels` is the part without rclpy (which topics become which
Foxglove channels, which are wanted, the sdk's WebSocket server); the rclpy
side is lls_sim.nodes.foxglove_bridge.
"""
