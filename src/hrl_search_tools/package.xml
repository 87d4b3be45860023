<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>hrl_search_tools</name>
  <version>0.1.0</version>
  <description>Command-line tools of hrl_search: a topic echo that finds the topic type from the graph, the mission runner behind scripts/demo.sh and its map picture, the paper's tables (scripts/paper_tables.sh) and the benchmarks (scripts/bench.sh).</description>
  <maintainer email="maintainers@hrl-search.org">hrl_search maintainers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>rclpy</exec_depend>
  <exec_depend>hrl_search_msgs</exec_depend>
  <exec_depend>hrl_search_core</exec_depend>
  <exec_depend>hrl_search_ros</exec_depend>
  <exec_depend>member_node</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-opencv</exec_depend>
  <exec_depend>ament_index_python</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <exec_depend>python3-mcap-pip</exec_depend>
  <exec_depend>hrl_search_sim</exec_depend>
  <exec_depend>leader_node</exec_depend>
  <exec_depend>builtin_interfaces</exec_depend>
  <exec_depend>rosgraph_msgs</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>std_msgs</exec_depend>

  <test_depend>ament_flake8</test_depend>
  <test_depend>ament_pep257</test_depend>
  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
