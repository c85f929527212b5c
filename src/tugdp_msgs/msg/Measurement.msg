# GNSS position and gyro-compass heading of the ship, NED "map_ned".
# The measured output y = eta + eta_w + noise (Kim & Jang 2012, section 2.3).
std_msgs/Header header

# y = [x (m), y (m), psi (rad)]; psi in [-pi, pi). Entries without a fresh sample hold the last one.
float64[3] y
# A fresh GNSS position sample (x, y) is in this message.
bool position_valid
# A fresh gyro heading sample (psi) is in this message.
bool heading_valid
# Covariance of y (m^2, m^2, rad^2), 3 x 3 row-major: the sensors' stated noise, or what the
# navsat converter took from a NavSatFix and an Imu. Empty: not stated (a bag older than it).
float64[] covariance
