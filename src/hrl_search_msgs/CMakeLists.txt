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

# Lint the generated code when testing and the linters are installed; a user building with
# BUILD_TESTING=ON and without them still builds (rosidl requires each one it is told to use).
set(lint_option "")
if(BUILD_TESTING)
  set(lint_option ADD_LINTER_TESTS)
  foreach(linter IN ITEMS ament_cmake_cppcheck ament_cmake_cpplint ament_cmake_flake8
                          ament_cmake_pep257 ament_cmake_uncrustify)
    find_package(${linter} QUIET)
    if(NOT ${linter}_FOUND)
      message(STATUS "${linter} not found: the generated code is not linted")
      set(lint_option "")
    endif()
  endforeach()
endif()

rosidl_generate_interfaces(${PROJECT_NAME}
  ${msg_files}
  ${srv_files}
  DEPENDENCIES builtin_interfaces std_msgs
  ${lint_option}
)

ament_export_dependencies(rosidl_default_runtime)
ament_package()
