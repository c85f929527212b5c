# What one tug did over the control period [t_k, t_k+1] and what it offers for step k+1
# (beyond the paper: an autonomous tug on a radio link). Published by the tug every step,
# stamped t_k, on tug_i/report; the plant sums the forces the tugs report and tugs/status k+1
# is assembled from these reports.
# frame_id: base_link_frd
std_msgs/Header header

# Its number 1..N in the fleet (its slot of tugs/command and of tugs/status).
uint16 tug
uint8 STATE_PUSHING=0
uint8 STATE_HOLDING=1
uint8 STATE_RAMPING=2
uint8 STATE_OFF=3
# What it did over the period: pushing its command, holding a missing one, ramping down, off.
uint8 state
# Mean force it delivered over the period, along its push direction (N), >= 0.
float64 force
# Its link delivered its command of step k.
bool command_received
# At t_k+1 it follows commands: the allocator may count on it.
bool available
# Its limit at t_k+1 (N): its f_max if available, else 0.
float64 f_max
