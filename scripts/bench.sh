#!/usr/bin/env bash
# Solver and learner benchmarks (JSON lines); pymdptoolbox is installed for this only.
set -euo pipefail
source "$(dirname "$0")/lib/env.sh"
pip install -q -r "$(dirname "$0")/../ros_ws/requirements-bench.txt"
exec python -m hrl_search_tools.bench "$@"
