#!/usr/bin/env bash
# Benchmarks (JSON lines).
#   scripts/bench.sh mission [--missions N] [--building FILE] [--policy NAME ...] [--draw]
#       headless missions of each team policy, paired by seed (--help for all options)
#   scripts/bench.sh [solver|learner ...]   solver and learner benchmarks (pymdptoolbox is
#       installed for these only)
set -euo pipefail
source "$(dirname "$0")/lib/env.sh"
if [[ ${1:-} == mission ]]; then
  shift
  exec python -m hrl_search_tools.mission_bench "$@"
fi
pip install -q -r "$(dirname "$0")/../ros_ws/requirements-bench.txt"
exec python -m hrl_search_core.bench "$@"
