"""ROS-side helpers shared by the hrl_search nodes: QoS, time, --help, the main runner."""
