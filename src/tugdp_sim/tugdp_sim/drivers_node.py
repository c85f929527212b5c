"""drivers: the simulated GNSS receiver and gyro compass as their drivers publish them
(sensors.output: navsatfix), in place of sensors.

Subscribes to the truth (ship/state), the measurement model's only input; publishes
sensors/fix (sensor_msgs/NavSatFix, WGS-84 about the datum) at the GNSS rate, with status
NO_FIX and no position in an outage, and sensors/imu (sensor_msgs/Imu, the heading as the
orientation of base_link in ENU) at the gyro rate, stamped with the sample's t_k. The stage
(tugdp_sim.stages.NavSatSensorsStage) run by the node adapter (tugdp_ros.stage_node).
"""
from __future__ import annotations

from tugdp_ros.stage_node import main_of, node_of
from tugdp_sim.stages import NavSatSensorsStage

DriversNode = node_of(NavSatSensorsStage, __name__)


def main() -> int:
    return main_of(NavSatSensorsStage)
