# The plan for one leg's next stance, published by lls_control/leg_angle_planner
# for the leg that has just lifted off (it recirculates during the other
# leg's stance and touches down when that one lifts off): the touch-down
# angle of eq. (2) with c3 from eq. (4), and the crank motion of eq. (1) for
# that stance, from the gait table at the commanded speed latched at the
# stance transition. At start the planner publishes one plan per leg with
# step_index 0 (the initial gait); the topic is transient-local (latched).

uint8 LEFT=0
uint8 RIGHT=1

# header.stamp: time of the event that produced the target. frame_id "base_link".
std_msgs/Header header

# The leg that will touch down with this angle: LEFT or RIGHT.
uint8 leg
# Commanded touch-down leg angle beta^TD [rad], from the body's forward axis,
# in (0, pi/2) (lls_control.conventions).
float64 beta_target
# Hip joint angle q [rad] that realises beta_target for this leg (joint
# "<leg>_hip", CCW from the body's forward axis: +beta left, -beta right).
float64 hip_target
# beta_des^TD [rad] used, from the gait table at the commanded speed.
float64 beta_des_td
# beta_des^LO [rad] used, from the gait table at the commanded speed.
float64 beta_des_lo
# Gains of eq. (2) used; c3 from eq. (4) [dimensionless].
float64 c1
float64 c2
float64 c3
# Crank angular velocity omega of eq. (1) for that stance [rad/s], > 0.
float64 omega
# Crank angle at touch-down, the phase phi of eq. (1) [rad] (lls_control.crank_trajectory).
float64 crank_phase_td
# Expected duration of that stance [s] (the gait table's step period).
float64 stance_duration
# Index of the stance this target is for: the touch-down that starts stance n
# brings the plan of stance n+1 (the other leg); 0 for the initial plans.
uint32 step_index
# The stance hip's yaw hold for that stance (lls_control/stance_yaw_hold.py; both gains 0: the free hip,
# the LLS pin joint): its PD [N m/rad, N m s/rad], the gait's touch-down yaw [rad] and yaw rate [rad/s]
# (paper frame) it runs from over stance_duration, and the course's yaw [rad] in the board's gyro frame.
float64 yaw_kp
float64 yaw_kd
float64 yaw_td
float64 yaw_rate_td
float64 course
