<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>tugdp_bringup</name>
  <version>0.1.0</version>
  <description>The tugdp berthing run as one launch file: every node of the graph with a scenario, then the summary.</description>
  <maintainer email="maintainers@tugdp.org">tugdp maintainers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>tugdp_core</exec_depend>
  <exec_depend>tugdp_sim</exec_depend>
  <exec_depend>tugdp_tug</exec_depend>
  <exec_depend>tugdp_observer</exec_depend>
  <exec_depend>tugdp_control</exec_depend>
  <exec_depend>tugdp_allocation</exec_depend>
  <!-- the launch runs tugdp_analysis's summary at the end (a process, not an import) -->
  <exec_depend>tugdp_analysis</exec_depend>
  <!-- launch/berthing.launch.py (not a module of the package) -->
  <exec_depend>launch</exec_depend>
  <exec_depend>launch_ros</exec_depend>
  <exec_depend>ros2launch</exec_depend>
  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
