#!/usr/bin/env bash
# Print the import graph of hrl_search_core (per module: the core modules and outside
# packages it imports); --check exits 1 on a cycle or on rclpy/pybullet/cv2/ament.
set -euo pipefail
source "$(dirname "$0")/lib/env.sh"
exec python -m hrl_search_tools.import_graph "$@"
