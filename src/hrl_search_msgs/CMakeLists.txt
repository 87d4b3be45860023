cmake_minimum_required(VERSION 3.8)
project(hrl_search_msgs)

find_package(ament_cmake REQUIRED)
find_package(rosidl_default_generators REQUIRED)
find_package(builtin_interfaces REQUIRED)
find_package(std_msgs REQUIRED)

set(msg_files
  "msg/Assignment.msg"
  "msg/BlockStatus.msg"
  "msg/GroundTruth.msg"
  "msg/Heartbeat.msg"
  "msg/MoveCommand.msg"
  "msg/RobotState.msg"
  "msg/TeamState.msg"
)
set(srv_files
  "srv/InjectFault.srv"
)

rosidl_generate_interfaces(${PROJECT_NAME}
  ${msg_files}
  ${srv_files}
  DEPENDENCIES builtin_interfaces std_msgs
  ADD_LINTER_TESTS
)

ament_export_dependencies(rosidl_default_runtime)
ament_package()
