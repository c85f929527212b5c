# Which tugs are pushing, as the tugs report it (beyond the paper: tug loss), at t_k.
# frame_id: base_link_frd
std_msgs/Header header

# Tug i is in contact and follows its command.
bool[4] available
# Pushing force limit of each tug [N] (0 for an unavailable tug).
float64[4] f_max
