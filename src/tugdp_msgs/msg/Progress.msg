# system/progress: the plant's wall-clock progress of a run, for the launcher and the tools
# that watch it (wall-clock data: never recorded). Published every progress_period_s of wall
# time, at the start, and at each gate.

bool started           # false: sim time has not started, `waiting` says what the graph lacks
float64 t_s            # sim time of the step published last (s)
float64 total_s        # sim time of the run's last step (s)
float64 wall_s         # wall time since sim time started (s)
uint32 missed          # missed deadlines of the DP chain so far
int64 gate             # the step the plant waits at for the launcher to play a fault; -1: none
string[] waiting       # before the start: what the graph lacks, one line per topic or node
