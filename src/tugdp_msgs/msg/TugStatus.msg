# Which tugs are pushing, as the tugs report it (beyond the paper: tug loss), at t_k.
# frame_id: base_link_frd
std_msgs/Header header

# Tug i is in contact and follows its command.
bool[] available
# Pushing force limit of each tug [N] (0 for an unavailable tug).
float64[] f_max
# Force each tug delivered, mean over the last control period [t_k-1, t_k] (N): the command
# through the tug's lag and rate limit (beyond the paper); 0 at k = 0.
float64[] force_delivered
# The wrench those forces delivered, B(alpha) force_delivered: [X (N), Y (N), N (N m)].
float64[3] tau_delivered
