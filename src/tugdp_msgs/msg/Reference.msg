# Output of the guidance reference model (Kim & Jang 2012 eq. 29), NED "map_ned".
std_msgs/Header header

# Desired pose eta_d [x_d (m), y_d (m), psi_d (rad)], psi_d in [-pi, pi).
float64[3] eta_d
# First derivative [m/s, m/s, rad/s].
float64[3] eta_d_dot
# Second derivative [m/s^2, m/s^2, rad/s^2].
float64[3] eta_d_ddot
