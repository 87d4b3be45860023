#!/usr/bin/env bash
# Solver and learner benchmarks (JSON lines); pymdptoolbox is installed for this only.
#
#   scripts/bench.sh BENCHMARK [options]   e.g. scripts/bench.sh solver (docs/benchmarks.md)
#   scripts/bench.sh BENCHMARK --help      the options of one benchmark
set -euo pipefail
if [[ ${1:-} == -h || ${1:-} == --help ]]; then
  awk 'NR == 1 { next } /^#/ { sub(/^# ?/, ""); print; next } { exit }' "$0"; exit 0
fi
source "$(dirname "$0")/lib/env.sh"
pip install -q -r "$(dirname "$0")/../ros_ws/requirements-bench.txt"
exec python -m hrl_search_core.bench "$@"
