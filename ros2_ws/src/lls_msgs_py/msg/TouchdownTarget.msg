# The leg-angle planner's next touch-down target, eq. (2) with c3 from
# eq. (4), published at each lift-off for the leg that recirculates next.

uint8 LEFT=0
uint8 RIGHT=1

# header.stamp: time of the event that produced the target. frame_id "base_link".
std_msgs/Header header

# The leg that will touch down with this angle: LEFT or RIGHT.
uint8 leg
# beta_{n+1}^TD [rad]: commanded touch-down leg angle (lls_control.conventions).
float64 beta_target
# hip joint angle [rad] that realises beta_target for this leg (joint "<leg>_hip").
float64 hip_target
# beta_des^TD [rad] used, from the gait table at the commanded speed.
float64 beta_des_td
# beta_des^LO [rad] used, from the gait table at the commanded speed.
float64 beta_des_lo
# Gains of eq. (2) used; c3 from eq. (4) [dimensionless].
float64 c1
float64 c2
float64 c3
# Index n+1 of the stance this target is for.
uint32 step_index
