# Sourced by every script in scripts/: build the workspace if it is missing or stale, then
# activate it (venv, ROS 2 Jazzy, ros_ws/install) in the calling shell. DDS traffic stays
# on this host (ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST) unless the caller set the range.
# Sourcing it in your own shell leaves your shell options (set -u, ...) as they were.
# shellcheck shell=bash

HRL_ROOT=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
export HRL_ROOT
"$HRL_ROOT/scripts/setup.sh" >&2 || return

# The ROS and venv setup scripts read unset variables: run them without -u, then restore
# the caller's -u (on for our scripts, usually off in an interactive shell).
case $- in *u*) _hrl_nounset=1 ;; *) _hrl_nounset=0 ;; esac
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
export ROS_AUTOMATIC_DISCOVERY_RANGE=${ROS_AUTOMATIC_DISCOVERY_RANGE:-LOCALHOST}
if ((_hrl_nounset)); then set -u; fi
unset _hrl_nounset
