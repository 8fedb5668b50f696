# The hip recirculation of one leg towards its touch-down of stance n, for the
# board's leg servo (lls_board/firmware/src/servo.c), sent by
# lls_control/hip_servo from the leg-angle planner's target (eqs. 2-4).
# At the leg's lift-off the board moves the hip on a minimum-jerk profile to
# hip_target within recirculation_fraction of the predicted swing and holds
# it; a plan that arrives during the swing re-targets it smoothly. Refusals,
# re-sends: as StancePlan.

uint8 LEFT=0
uint8 RIGHT=1

# header.stamp: time of the contact event the plan was made from (0 for the initial plans).
std_msgs/Header header

# The leg: LEFT or RIGHT.
uint8 leg
# Stance index n whose touch-down this swing leads to; 0: the initial plan.
uint32 step_index
# Hip joint angle q at touch-down [rad] (joint "<leg>_hip", REP-103, CCW from the
# body's forward axis): in (0, pi/2) for LEFT, in (-pi/2, 0) for RIGHT.
float64 hip_target
# Hip PD stiffness [N m/rad], > 0, and damping [N m s/rad], >= 0.
float64 kp
float64 kd
# Inertia feed-forward on the profile's acceleration [kg m^2], >= 0.
float64 inertia_feedforward
# Part of the predicted swing used to reach hip_target, in (0, 1].
float64 recirculation_fraction
