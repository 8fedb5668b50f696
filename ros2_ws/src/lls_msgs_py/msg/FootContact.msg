# A debounced foot-contact change, as the board's leg servo detected it on its
# own contact switch (lls_board/firmware/src/servo.c), published by the bridge at
# once, one message per change (a lift-off and a touch-down in the same
# sample: the lift-off first).

uint8 LEFT=0
uint8 RIGHT=1

# header.stamp: board time of the first sample of the new state (the debounce
# delay does not shift it). header.frame_id: "base_link".
std_msgs/Header header

# The foot that changed: LEFT or RIGHT.
uint8 leg
# The debounced switches after this change: true while that foot's claws are engaged.
bool left
bool right
# Hip joint angle q of the leg that changed, at that sample [rad] (joint
# "<leg>_hip", lls_control/conventions.py).
float64 hip_angle
# Stance index n under way after the change (eqs. 2-4): +1 at every touch-down.
uint32 step_index
# Crank joint angle of that leg at that sample [rad] (joint "<leg>_crank"); with the
# hip angle it gives the unloaded leg's foot position (lls_control/leg_odometry.py).
float64 crank_angle
# The board's integral of its yaw-rate gyro at that sample [rad] (CCW about +z, zero
# at arming); NaN on a board without a gyro.
float64 yaw
