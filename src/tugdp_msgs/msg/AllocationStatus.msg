# Result of the constrained thrust allocation at one control instant.
# Wrenches [X (N), Y (N), N (N m)] in body FRD "base_link_frd".
std_msgs/Header header

# Demanded wrench tau_c from the controller.
float64[3] tau_demanded
# Achieved wrench B(alpha) f with the allocated thrusts.
float64[3] tau_achieved
# Residual tau_demanded - tau_achieved.
float64[3] residual
# Thrust of each tug (N).
float64[] force
# Tug i sits at one of its bounds (0 or f_max[i]) within a tolerance of 1e-9 N.
bool[] saturated_low
bool[] saturated_high
# Solver outcome: one of the constants below; status_text is the solver's own string.
uint8 STATUS_SOLVED=0
uint8 STATUS_SOLVED_INACCURATE=1
uint8 STATUS_FAILED_SAFE_OUTPUT=2
uint8 STATUS_INVALID_INPUT_SAFE_OUTPUT=3
uint8 status
string status_text
# Solver iterations used.
uint32 iterations
# Tugs the allocation used (from tugs/status).
bool[] available
# Directions +X, -X, +Y, -Y, +N, -N (body) in which the available tugs cannot push at all.
bool[6] unreachable
