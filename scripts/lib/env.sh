# Sourced by every script in scripts/: build the workspace if it is missing or stale, then
# activate it (venv, ROS 2 Jazzy, ros_ws/install) in the calling shell.
# shellcheck shell=bash

HRL_ROOT=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
export HRL_ROOT
"$HRL_ROOT/scripts/setup.sh" >&2

set +u
if [[ -f /opt/ros/jazzy/setup.bash && ( -d /opt/ros/jazzy || "${ROS_DISTRO:-}" == jazzy ) ]]; then
  # shellcheck disable=SC1091
  source /opt/ros/jazzy/setup.bash
fi
# shellcheck disable=SC1091
source "$HRL_ROOT/ros_ws/venv/bin/activate"
export AMENT_PREFIX_PATH="$HRL_ROOT/ros_ws/venv${AMENT_PREFIX_PATH:+:$AMENT_PREFIX_PATH}"
# shellcheck disable=SC1091
source "$HRL_ROOT/ros_ws/install/setup.bash"
set -u
