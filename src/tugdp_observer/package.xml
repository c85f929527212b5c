<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>tugdp_observer</name>
  <version>0.1.0</version>
  <description>Fossen and Strand passive nonlinear observer (wave filter, bias and velocity estimation) for tugdp.</description>
  <maintainer email="maintainers@tugdp.org">tugdp maintainers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>tugdp_core</exec_depend>
  <exec_depend>tugdp_ros</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-scipy</exec_depend>
  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
