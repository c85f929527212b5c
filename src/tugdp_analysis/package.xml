<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>tugdp_analysis</name>
  <version>0.1.0</version>
  <description>Tools on a tugdp run: summary, time series, figures, animation and replay from a bag, the live topics, the live view for Foxglove (a WebSocket server), the DP capability analysis, and the sweep layer (many in-process runs on Dask distributed, resumable).</description>
  <maintainer email="maintainers@tugdp.org">tugdp maintainers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>tugdp_core</exec_depend>
  <exec_depend>tugdp_ros</exec_depend>
  <exec_depend>tugdp_msgs</exec_depend>
  <exec_depend>tugdp_sim</exec_depend>
  <exec_depend>tugdp_tug</exec_depend>
  <exec_depend>rclpy</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <exec_depend>python3-mcap-pip</exec_depend>
  <exec_depend>python3-matplotlib</exec_depend>
  <exec_depend>python3-pil</exec_depend>
  <exec_depend>python3-distributed</exec_depend>
  <exec_depend>python3-websockets</exec_depend>
  <!-- the live view's WebSocket server: foxglove-sdk from PyPI (no rosdep key; requirements.lock) -->
  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
