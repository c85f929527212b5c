# The fleet at t_k as its tugs reported it for step k-1 (beyond the paper: tug dynamics, links, loss).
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
uint8 STATE_PUSHING=0
uint8 STATE_HOLDING=1
uint8 STATE_RAMPING=2
uint8 STATE_OFF=3
# What each tug did over [t_k-1, t_k]: pushing its command, holding a missing one (its radio
# link lost it), ramping down after holding too long, off (at zero, or out of contact).
uint8[] state
# Its link delivered its command of step k-1.
bool[] command_received
# The plant counts it lost: its report did not come (a silent tug); it pushes nothing.
bool[] lost
