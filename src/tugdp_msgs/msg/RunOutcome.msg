# system/outcome: the plant's outcome of the run, published once after its last step (recorded).
# stamp: t of that step; frame_id empty.
std_msgs/Header header
uint64 steps             # steps integrated
uint64 steps_expected    # the run's steps N
uint32 missed_deadlines  # steps the DP chain missed its wall-clock deadline (the command was held)
uint32 stale_commands    # steps integrated with a held command
float64 wall_time_s      # wall time from the start of sim time to the last step (s); wall-clock data
# The tugs counted lost at the end (tug_i): no NodeExit is awaited from them.
string[] lost_tugs
