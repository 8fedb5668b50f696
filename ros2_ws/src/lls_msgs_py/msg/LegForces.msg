# Simulation ground truth (analysis only; the robot cannot measure this):
# the force each leg exerts on the body, in the world frame "odom"
# (REP-103: x, y in the plane, z up), and its axial components.

# header.stamp: sim time. header.frame_id: "odom".
std_msgs/Header header

# Force of the left / right leg on the body at the hip [N], world frame.
geometry_msgs/Vector3 left_force
geometry_msgs/Vector3 right_force
# Axial leg force, positive in compression (pushing the body away from the foot) [N].
float64 left_axial
float64 right_axial
# true while that foot is pinned to the ground (stance).
bool left_stance
bool right_stance
