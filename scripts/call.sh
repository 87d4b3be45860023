#!/usr/bin/env bash
# Call a ROS 2 service with a YAML request, like `ros2 service call`, without ros2cli.
#
#   scripts/call.sh SERVICE TYPE [YAML] [--timeout S]
#
# Prints the request and the response as YAML; exits 1 if no service answers in time.
# Example: scripts/call.sh /sim/inject_fault hrl_search_msgs/srv/InjectFault \
#            '{robot_name: member_2, fault: 1}'
set -euo pipefail
if [[ $# -lt 1 || $1 == -h || $1 == --help ]]; then
  awk 'NR == 1 { next } /^#/ { sub(/^# ?/, ""); print; next } { exit }' "$0"
  [[ $# -ge 1 ]] && exit 0 || exit 2
fi
source "$(dirname "$0")/lib/env.sh"
exec "$HRL_ROOT/ros_ws/install/hrl_search_tools/lib/hrl_search_tools/call" "$@"
