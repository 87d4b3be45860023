#!/usr/bin/env bash
# Print the messages on a topic as YAML, like `ros2 topic echo`.
#
#   scripts/echo.sh <topic> [type] [--once] [--timeout S] [--no-arr]
#
# Uses `ros2 topic echo` when a ros2 command exists; otherwise our rclpy tool
# (hrl_search_tools echo), which finds the topic's type from the graph, so it works for
# hrl_search_msgs and the standard messages alike. Exits 1 if --timeout passes with no message.
# Example: scripts/echo.sh /member_1/heartbeat --once
set -euo pipefail
if [[ $# -lt 1 || $1 == -h || $1 == --help ]]; then
  awk 'NR == 1 { next } /^#/ { sub(/^# ?/, ""); print; next } { exit }' "$0"
  [[ $# -ge 1 ]] && exit 0 || exit 2
fi
source "$(dirname "$0")/lib/env.sh"
if command -v ros2 >/dev/null 2>&1; then
  args=() timeout=
  while [[ $# -gt 0 ]]; do
    case "$1" in
      --timeout) timeout=$2; shift 2 ;;
      *) args+=("$1"); shift ;;
    esac
  done
  if [[ -n $timeout ]]; then exec timeout "$timeout" ros2 topic echo "${args[@]}"; fi
  exec ros2 topic echo "${args[@]}"
fi
exec "$HRL_ROOT/ros_ws/install/hrl_search_tools/lib/hrl_search_tools/echo" "$@"
