# State of the observer: the passive nonlinear one (Fossen & Strand 1999; Kim & Jang 2012 eq. 10)
# or the Kalman filter beside it (observer.kind).
# World frame: local NED "map_ned"; body frame: FRD "base_link_frd".
std_msgs/Header header

# Low-frequency pose estimate [x (m), y (m), psi (rad)] in NED, psi in [-pi, pi).
float64[3] eta_hat
# Low-frequency velocity estimate [u (m/s), v (m/s), r (rad/s)] in body FRD.
float64[3] nu_hat
# Bias estimate [b_x (N), b_y (N), b_psi (N m)] in NED (enters the ship as R^T(psi) b).
float64[3] b_hat
# Wave-induced motion estimate eta_w_hat = xi_hat[3:6]: [x_w (m), y_w (m), psi_w (rad)] in NED.
float64[3] eta_w_hat
# Full wave-filter state xi_hat (first three: integral states (m s, m s, rad s); last three: eta_w_hat).
float64[6] xi_hat
# Innovation y_k - y_hat(t_k-1) injected over the last step [m, m, rad], heading wrapped
# to [-pi, pi); zero for entries without a fresh sample.
float64[3] innovation
# Whether this step injected a measurement (false: pure propagation).
bool measurement_used
# This step's GNSS fix was rejected by the innovation gate (beyond the paper).
bool position_rejected
# GNSS fixes rejected by the gate since the start.
uint32 rejected_total
# Time since the last GNSS position fix the observer used [s] (grows during an outage).
float64 since_position_fix_s
# Diagonal of the estimate's covariance over [xi_hat (6), eta_hat (3), b_hat (3), nu_hat (3)],
# in those states' units squared (observer.kind kalman); empty for an observer that has none
# (the passive one). Beyond the paper.
float64[] covariance
# The wave peak frequency the observer's wave model holds per DOF (rad/s): observer.omega_0
# (0: no wave model; every field is finite, as every reader admits). A fixed field after
# `covariance`, so that an empty covariance needs no alignment at the message's end, which
# CDR readers do not all agree on.
float64[3] omega_hat
