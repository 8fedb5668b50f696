# Per-joint impedance setpoints. The bridge (sim) or the board (hardware)
# executes, at its own rate, for each joint i:
#   tau_i = kp_i (position_i - q_i) + kd_i (velocity_i - qd_i) + effort_i
# Arrays are parallel and all the same length as name; a joint not named
# keeps its last setpoint until the command timeout, then gets zero torque.
# Units: joint-side (after the gearhead), SI.

# header.stamp: stamp of the /joint_states sample this command answers (the
# bridge uses it in lockstep mode to know the tick has been served).
std_msgs/Header header

# Joint names: left_hip, left_crank, right_hip, right_crank.
string[] name
# Desired position q_des [rad].
float64[] position
# Desired velocity qd_des [rad/s].
float64[] velocity
# Feed-forward torque tau_ff [N m].
float64[] effort
# Stiffness gain kp [N m / rad], >= 0.
float64[] kp
# Damping gain kd [N m s / rad], >= 0.
float64[] kd
