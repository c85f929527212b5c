# Thrust command to the pushing-only tugs, one entry per tug (any number), stamped with the
# control instant t_k.
# Frame: ship body frame, FRD (x forward, y starboard, z down), frame_id "base_link_frd".
std_msgs/Header header

# Commanded push force of tug i (N), 0 <= force[i] <= f_max[i].
float64[] force
# Push direction of tug i (rad), measured from body x towards body y (clockwise seen from above).
float64[] push_angle
# Contact point of tug i on the hull, body x (m) and body y (m).
float64[] contact_x
float64[] contact_y
# Tug i is available for allocation (false: its force is 0 by construction).
bool[] available
