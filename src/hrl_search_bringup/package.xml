<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>hrl_search_bringup</name>
  <version>0.1.0</version>
  <description>Launch files of hrl_search for ros2 launch: the whole team (sim, leader, members), one member, the leader alone; robots, namespaces, parameter files, remaps and the building as arguments.</description>
  <maintainer email="maintainers@hrl-search.org">hrl_search maintainers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>ros2launch</exec_depend>
  <exec_depend>launch_yaml</exec_depend>
  <exec_depend>launch_ros</exec_depend>
  <exec_depend>leader_node</exec_depend>
  <exec_depend>member_node</exec_depend>
  <exec_depend>hrl_search_sim</exec_depend>

  <test_depend>ament_flake8</test_depend>
  <test_depend>ament_index_python</test_depend>
  <test_depend>ament_pep257</test_depend>
  <test_depend>hrl_search_tools</test_depend>
  <test_depend>python3-pytest</test_depend>
  <test_depend>python3-yaml</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
