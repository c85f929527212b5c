# system/exit: what a tugdp node received and rejected over the run, published once as it exits
# (recorded). The recorder closes the bag once it holds the plant's RunOutcome and every
# expected node's NodeExit.
# stamp: t of the last step the node admitted (the recorder's: the bag's last log time);
# frame_id empty.
std_msgs/Header header
# Its name in the graph (tug_i for a tug).
string node
# Every topic it received on (resolved names, sorted); received[i] and rejected[i] are topic i's
# counts (tugdp_ros.admission: a rejected message was received but not used). 4-byte counts:
# an empty sequence then needs no alignment, which CDR readers do not all agree on.
string[] topics
uint32[] received
uint32[] rejected
