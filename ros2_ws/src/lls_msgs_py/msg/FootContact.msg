# Raw foot-contact switches, as the bridge (sim or board) reads them, before
# any debouncing. One sample per control tick.

# header.stamp: time the switches were sampled. header.frame_id: "base_link".
std_msgs/Header header

# true while the left foot's claws are engaged with the ground.
bool left
# true while the right foot's claws are engaged with the ground.
bool right
