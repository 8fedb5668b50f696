"""Recording the graph to MCAP (openable in Foxglove) and plotting recordings.

Pure Python (mcap, mcap-ros2-support); the rclpy side is lls_sim.nodes.recorder.
"""
