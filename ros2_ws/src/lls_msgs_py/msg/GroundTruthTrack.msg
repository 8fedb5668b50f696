# Simulation ground truth (analysis only; the robot cannot measure this):
# the samples of /ground_truth/odom since the last message, oldest first, as
# one message. The supervisor takes this; a lockstep bridge at 25x real time
# would otherwise send 1250 Odometry messages a second, and each costs it
# 130-300 us of CPU on a 2-core machine (docs/node_graph.md).
# World frame "odom" (REP-103/105); the twist is in the world frame too.

# header.stamp: the last sample's sim time. header.frame_id: "odom".
std_msgs/Header header

# One entry per sample, all arrays the same length.
float64[] t          # sim time [s]
float64[] x          # body position [m]
float64[] y
float64[] yaw        # heading [rad], counter-clockwise from x
float64[] vx         # body velocity [m/s], world frame
float64[] vy
float64[] yaw_rate   # [rad/s]
