"""navsat: sensor_msgs/NavSatFix and sensor_msgs/Imu into the observer's measurement.

Reads sensors/fix (a GNSS receiver's fixes, WGS-84) and sensors/imu (a gyro compass's or an
IMU's orientation, REP-103/145) and publishes sensors/measurement in map_ned, the tangent
plane at the datum (sensors.datum_lat_deg, sensors.datum_lon_deg), with y's covariance: a
fix's NavSatStatus honoured (no fix, no position), its ENU covariance turned into NED, the
stated noise where a driver gives none (tugdp_observer.navsat). In the lockstep it runs each
step on /clock, taking each sensor's message at the steps that sensor publishes at. The stage
(tugdp_observer.stages.NavSatStage) run by the node adapter (tugdp_ros.stage_node).
"""
from __future__ import annotations

from tugdp_observer.stages import NavSatStage
from tugdp_ros.stage_node import main_of, node_of

NavsatNode = node_of(NavSatStage, __name__)


def main() -> int:
    return main_of(NavSatStage)
