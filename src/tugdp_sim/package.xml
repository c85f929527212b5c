<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>tugdp_sim</name>
  <version>0.1.0</version>
  <description>Ship-plus-disturbance plant, GNSS/gyro sensors, scenarios and the in-process closed loop of tugdp.</description>
  <maintainer email="maintainers@tugdp.org">tugdp maintainers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>tugdp_core</exec_depend>
  <exec_depend>tugdp_ros</exec_depend>
  <exec_depend>tugdp_msgs</exec_depend>
  <exec_depend>tugdp_observer</exec_depend>
  <exec_depend>tugdp_control</exec_depend>
  <exec_depend>tugdp_allocation</exec_depend>
  <exec_depend>tugdp_tug</exec_depend>
  <exec_depend>ament_index_python</exec_depend>
  <exec_depend>rclpy</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>nav_msgs</exec_depend>
  <exec_depend>visualization_msgs</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <exec_depend>python3-mcap-pip</exec_depend>
  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
