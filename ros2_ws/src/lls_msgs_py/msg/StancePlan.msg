# The crank motion of one leg's stance n, eq. (1), for the board's leg servo
# (lls_board/firmware/src/servo.c), sent by lls_control/crank_servo before that
# leg's touch-down. From the touch-down the board turns the crank at omega,
# so the rest length is l(t) = l0 - l_dev sin(omega t + crank_phase_td); in
# the swing after the stance it resets the crank within reset_fraction of the
# predicted swing. The board refuses a plan with a NaN, a field out of range
# or a step_index of a stance already begun (counted by reason in /diagnostics);
# the leg then keeps its last plan. Plans are re-sent periodically: an
# identical re-send changes nothing.

uint8 LEFT=0
uint8 RIGHT=1

# header.stamp: time of the contact event the plan was made from (0 for the initial plans).
std_msgs/Header header

# The leg: LEFT or RIGHT.
uint8 leg
# Stance index n this plan is for (eqs. 2-4); 0: the initial plan (serves stances 0 and 1).
uint32 step_index
# Crank angular velocity omega of eq. (1) [rad/s], in (0, 200].
float64 omega
# Phase phi of eq. (1) at touch-down [rad], in [-pi, pi].
float64 crank_phase_td
# Crank PD stiffness [N m/rad], > 0, and damping [N m s/rad], >= 0.
float64 kp
float64 kd
# Part of the predicted swing in which the crank is reset to its touch-down angle, in (0, 1].
float64 reset_fraction
# The stance hip's yaw hold (lls_control/stance_yaw_hold.py): the hip motor turns the body towards the
# gait's stance yaw on the board's gyro. yaw_kp [N m/rad] and yaw_kd [N m s/rad] >= 0; both 0 (the
# default): the hip is free, the LLS model's pin joint.
float64 yaw_kp
float64 yaw_kd
# Its reference: the gait's touch-down yaw [rad] and yaw rate [rad/s] in the paper frame (as the gait
# table's theta and theta_dot), |yaw_td| <= pi/2, |yaw_rate_td| <= 50; the stance time [s] in (0, 2]
# over which it runs to their mirror image.
float64 yaw_td
float64 yaw_rate_td
float64 stance_time 0.16
# The course's yaw [rad] in the board's gyro frame (its integral since arming).
float64 course
