#!/usr/bin/env bash
# Run one node of the workspace, like `ros2 run`.
#
#   scripts/run_node.sh <package> <executable> [args...] [--ros-args ...]
#
# Uses `ros2 run` when a ros2 command exists; otherwise runs the installed executable
# ros_ws/install/<package>/lib/<package>/<executable> directly (which is what `ros2 run`
# execs), with the same arguments, --ros-args and --params-file included.
# Example: scripts/run_node.sh member_node member --ros-args -r __ns:=/member_1
set -euo pipefail
if [[ $# -lt 2 || $1 == -h || $1 == --help ]]; then
  awk 'NR == 1 { next } /^#/ { sub(/^# ?/, ""); print; next } { exit }' "$0"
  [[ $# -ge 1 && ( $1 == -h || $1 == --help ) ]] && exit 0 || exit 2
fi
source "$(dirname "$0")/lib/env.sh"
package=$1 executable=$2
shift 2
if command -v ros2 >/dev/null 2>&1; then
  exec ros2 run "$package" "$executable" "$@"
fi
prefix="$HRL_ROOT/ros_ws/install/$package"
binary="$prefix/lib/$package/$executable"
if [[ ! -x "$binary" ]]; then
  echo "run_node.sh: no executable '$executable' in package '$package'" >&2
  if [[ -d "$prefix/lib/$package" ]]; then
    echo "  executables of $package: $(ls "$prefix/lib/$package" | tr '\n' ' ')" >&2
  else
    echo "  packages: $(ls "$HRL_ROOT/ros_ws/install" | grep -v '\.' | tr '\n' ' ')" >&2
  fi
  exit 2
fi
exec "$binary" "$@"
