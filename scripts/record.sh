#!/usr/bin/env bash
# Record every topic of the ROS graph to an MCAP file, like `ros2 bag record -a -s mcap`.
#
#   scripts/record.sh FILE.mcap [--topics T1 T2 ...] [--duration S]
#
# Our rclpy tool (hrl_search_tools record): rosbag2's MCAP layout (ros2msg schemas, CDR
# messages), so `ros2 bag info FILE.mcap` and Foxglove open it. Stops on Ctrl-C or SIGTERM.
# Example: scripts/record.sh /tmp/team.mcap --duration 30
set -euo pipefail
if [[ $# -lt 1 || $1 == -h || $1 == --help ]]; then
  awk 'NR == 1 { next } /^#/ { sub(/^# ?/, ""); print; next } { exit }' "$0"
  [[ $# -ge 1 ]] && exit 0 || exit 2
fi
source "$(dirname "$0")/lib/env.sh"
exec "$HRL_ROOT/ros_ws/install/hrl_search_tools/lib/hrl_search_tools/record" "$@"
