# Simulation truth, for recording and evaluation only: no estimator or controller subscribes.
# World frame NED "map_ned", body frame FRD "base_link_frd".
std_msgs/Header header

# Low-frequency pose eta = [x (m), y (m), psi (rad)], psi in [-pi, pi).
float64[3] eta
# Body velocity nu = [u (m/s), v (m/s), r (rad/s)].
float64[3] nu
# Slowly varying bias b = [N, N, N m] in NED (eq. 8).
float64[3] b
# Wave-induced motion eta_w = [x_w (m), y_w (m), psi_w (rad)] (eq. 9).
float64[3] eta_w
# Full wave state xi = [xi_1 (m s, m s, rad s), xi_2 = eta_w].
float64[6] xi
# Unwrapped heading (rad), continuous through +-pi, for exact comparison across modes.
float64 psi_unwrapped
