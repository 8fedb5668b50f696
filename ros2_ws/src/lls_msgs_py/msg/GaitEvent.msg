# A foot-contact event of one leg: touch-down (stance starts) or lift-off
# (stance ends), as detected by lls_control/contact_detector.
# Angles follow lls_control/conventions.py (REP-103, radians).

uint8 LEFT=0
uint8 RIGHT=1
uint8 TOUCHDOWN=0
uint8 LIFTOFF=1

# header.stamp: time of the event (sim time when use_sim_time is true).
# header.frame_id: "base_link" (the body frame the angles are measured in).
std_msgs/Header header

# Which leg: LEFT or RIGHT.
uint8 leg
# What happened: TOUCHDOWN or LIFTOFF.
uint8 event
# Hip joint angle q of that leg at the event [rad] (joint "<leg>_hip"):
# counter-clockwise about +z from the body's forward axis to the hip->foot
# vector (REP-103; positive for a left foot, negative for a right one).
float64 hip_angle
# The same angle as the LLS leg angle beta [rad], in (0, pi/2): measured from
# the body's forward axis at TOUCHDOWN (beta^TD) and from its rearward axis at
# LIFTOFF (beta^LO), towards the stance side (lls_control.conventions).
float64 beta
# Stance index n of eqs. (2)-(4): increments at every touch-down, starts at 0.
uint32 step_index
# Crank joint angle of that leg at the event [rad] (joint "<leg>_crank"); NaN if not measured.
float64 crank_angle
# The board's gyro-integrated yaw at the event [rad] (CCW about +z, zero at arming);
# NaN on a robot without a gyro.
float64 yaw
