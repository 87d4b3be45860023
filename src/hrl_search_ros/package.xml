<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>hrl_search_ros</name>
  <version>0.1.0</version>
  <description>ROS-side helpers shared by the hrl_search nodes: the QoS profiles (defined once), time conversion, the nodes' --help and their main() runner.</description>
  <maintainer email="maintainers@hrl-search.org">hrl_search maintainers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>rclpy</exec_depend>
  <exec_depend>builtin_interfaces</exec_depend>
  <exec_depend>diagnostic_msgs</exec_depend>
  <exec_depend>rcl_interfaces</exec_depend>
  <exec_depend>ament_index_python</exec_depend>
  <exec_depend>hrl_search_core</exec_depend>
  <exec_depend>hrl_search_msgs</exec_depend>

  <test_depend>std_msgs</test_depend>
  <test_depend>ament_flake8</test_depend>
  <test_depend>ament_pep257</test_depend>
  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
