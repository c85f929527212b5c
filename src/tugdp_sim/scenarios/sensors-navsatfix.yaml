# Beyond the paper: the paper's run with sensors that publish what a GNSS receiver and a gyro
# compass give (sensor_msgs/NavSatFix about a datum, sensor_msgs/Imu), turned into the
# observer's measurement by the navsat converter: the same samples of the same noise, so the
# run ends where the paper's does but for the rounding of the round trip through latitude and
# longitude.
extends: paper
meta:
  name: {value: sensors-navsatfix, source: ours, reason: "bundled standard-sensor scenario"}
  description: {value: "the paper's run fed by NavSatFix and Imu through the navsat converter", source: ours, reason: "the chain a real vessel's GNSS and compass drivers feed, exercised end to end"}
overrides:
  sensors.output: {value: navsatfix, source: ours, reason: "sensor_msgs/NavSatFix at the GNSS rate (no fix in an outage) and sensor_msgs/Imu at the gyro rate, about the datum sensors.datum_lat_deg, sensors.datum_lon_deg"}
