#!/usr/bin/env bash
# Inspect the topics of the ROS graph, like `ros2 topic`, without ros2cli.
#
#   scripts/topic.sh list [-t]                      the topics (-t: with their types)
#   scripts/topic.sh info TOPIC [-v]                type, publishers, subscribers (-v: QoS)
#   scripts/topic.sh hz TOPIC [--count N] [--duration S] [--window N]
#
# Our rclpy tool (hrl_search_tools topic); `scripts/topic.sh <command> --help` for the options.
# Example: scripts/topic.sh hz /member_1/camera/image_raw --duration 5
set -euo pipefail
if [[ $# -lt 1 || $1 == -h || $1 == --help ]]; then
  awk 'NR == 1 { next } /^#/ { sub(/^# ?/, ""); print; next } { exit }' "$0"
  [[ $# -ge 1 ]] && exit 0 || exit 2
fi
source "$(dirname "$0")/lib/env.sh"
exec "$HRL_ROOT/ros_ws/install/hrl_search_tools/lib/hrl_search_tools/topic" "$@"
