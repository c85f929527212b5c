# system/fleet: a tug the plant counted lost, or back, from step k (recorded).
# stamp: t_k; frame_id empty.
std_msgs/Header header
uint16 tug               # its number i (tug_i)
uint8 LOST=0
uint8 REJOINED=1
uint8 event
uint8 DEADLINE=0         # no report within the step's deadline
uint8 LIVELINESS=1       # its report writer's liveliness lost
uint8 HANDSHAKE=2        # it asked to join and was granted (REJOINED)
uint8 detected_by
string text              # the same, for a person
