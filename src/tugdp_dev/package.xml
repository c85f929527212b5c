<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>tugdp_dev</name>
  <version>0.1.0</version>
  <description>The development tools of a tugdp checkout (scripts/tugdp's subcommands): the run launcher and its layouts, the bench and its helper processes, chaos, the Monte Carlo and tuning studies, the golden bag, the generated documents and their templates, and the real viewer of the viewer tests.</description>
  <maintainer email="maintainers@tugdp.org">tugdp maintainers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>tugdp_core</exec_depend>
  <exec_depend>tugdp_ros</exec_depend>
  <exec_depend>tugdp_msgs</exec_depend>
  <exec_depend>tugdp_observer</exec_depend>
  <exec_depend>tugdp_control</exec_depend>
  <exec_depend>tugdp_allocation</exec_depend>
  <exec_depend>tugdp_tug</exec_depend>
  <exec_depend>tugdp_sim</exec_depend>
  <exec_depend>tugdp_analysis</exec_depend>
  <exec_depend>rclpy</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-scipy</exec_depend>
  <exec_depend>python3-matplotlib</exec_depend>
  <exec_depend>python3-pil</exec_depend>
  <exec_depend>python3-jinja2</exec_depend>
  <exec_depend>python3-optuna-pip</exec_depend>
  <!-- also the checkout's scripts/tugdp_env (standard library only; chaos reads its domain locks) -->
  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
