cmake_minimum_required(VERSION 3.8)
project(tugdp_msgs)

find_package(ament_cmake REQUIRED)
find_package(rosidl_default_generators REQUIRED)
find_package(std_msgs REQUIRED)

rosidl_generate_interfaces(${PROJECT_NAME}
  "msg/AllocationStatus.msg"
  "msg/FleetEvent.msg"
  "msg/Handshake.msg"
  "msg/Measurement.msg"
  "msg/NodeExit.msg"
  "msg/Progress.msg"
  "msg/ObserverState.msg"
  "msg/Reference.msg"
  "msg/RunOutcome.msg"
  "msg/ShipState.msg"
  "msg/TugCommand.msg"
  "msg/TugReport.msg"
  "msg/TugStatus.msg"
  DEPENDENCIES std_msgs
)

ament_export_dependencies(rosidl_default_runtime)
ament_package()
