<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>tugdp_core</name>
  <version>0.1.0</version>
  <description>The pure numerical core of tugdp (no rclpy): shared maths, the ship and disturbance models, tug geometry, the scenario schema with all its validation, and the node graph as data.</description>
  <maintainer email="maintainers@tugdp.org">tugdp maintainers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <exec_depend>python3-pymap3d</exec_depend>
  <test_depend>python3-pytest</test_depend>
  <test_depend>python3-pyproj</test_depend>
  <test_depend>python3-scipy</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
