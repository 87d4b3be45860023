#!/usr/bin/env bash
# Run the whole hrl_search team on a building: the main job.
#
#   scripts/demo.sh [--building FILE] [--timeout S] [--log-dir DIR]
#
# Installs and builds whatever is missing first (scripts/setup.sh), then starts every node
# as its own process, runs the mission, stops everything it started (also on Ctrl-C) and
# prints a summary and, as its last line, one JSON object. Run with --help for all options.
set -euo pipefail
source "$(dirname "$0")/lib/env.sh"
cd "$HRL_ROOT"
# Keep the team's DDS traffic on this host unless the caller chose otherwise.
export ROS_AUTOMATIC_DISCOVERY_RANGE=${ROS_AUTOMATIC_DISCOVERY_RANGE:-LOCALHOST}
exec "$HRL_ROOT/ros_ws/install/hrl_search_tools/lib/hrl_search_tools/mission" "$@"
