#!/usr/bin/env bash
# Benchmarks, one JSON object per line:
#   scripts/bench.sh solver [--quick]   solvers (against pymdptoolbox) and learners
#   scripts/bench.sh mission [--missions N] [--building FILE] [--policy NAME ...] [--draw]
#                                       headless missions of each team policy, paired by
#                                       seed: a table, then one JSON line (--help)
#   scripts/bench.sh buildings [--buildings N] [--seed S] [--missions M] [--draw] [--robots R]
#                                       the mission benchmark on N buildings drawn at
#                                       random (never seen; shape options in --help): each
#                                       one's figures and verdict against the baseline,
#                                       pooled figures, the difference across the
#                                       buildings, then one JSON line (--help)
#   scripts/bench.sh buildings --combine RUN.txt ...
#                                       the same judged over the buildings of earlier
#                                       runs' saved outputs together (other seeds)
#   scripts/bench.sh live [--missions N] [--building FILE] [--keep-tables] [--first-seed S]
#                                       missions of the real node graph (the demo), one
#                                       per seed: a table, then one JSON line (--help)
#   scripts/bench.sh leader-load [--members N] [--duration S]
#                                       the leader's failure detector with N fake members
#                                       (policy off): one JSON line (--help)
#   scripts/bench.sh faults [--runs N] [--kinds K ...] [--fault-free N] [--building FILE]
#                                       every fault kind against a live team, false alarms
#                                       beside busy cores, a fuzz phase: one JSON line (--help)
set -euo pipefail
if [[ ${1:-} == -h || ${1:-} == --help ]]; then
  awk 'NR == 1 { next } /^#/ { sub(/^# ?/, ""); print; next } { exit }' "$0"; exit 0
fi
source "$(dirname "$0")/lib/env.sh"
command=${1:-}
case "$command" in
  solver)
    # pymdptoolbox is installed for this benchmark only.
    pip install -q -r "$(dirname "$0")/../ros_ws/requirements-bench.txt"
    exec python -m hrl_search_tools.bench "$@" ;;
  mission)
    shift
    exec python -m hrl_search_tools.mission_bench "$@" ;;
  buildings)
    shift
    exec python -m hrl_search_tools.building_bench "$@" ;;
  live)
    shift
    export ROS_AUTOMATIC_DISCOVERY_RANGE=${ROS_AUTOMATIC_DISCOVERY_RANGE:-LOCALHOST}
    exec python -m hrl_search_tools.live_bench "$@" ;;
  leader-load)
    shift
    export ROS_AUTOMATIC_DISCOVERY_RANGE=${ROS_AUTOMATIC_DISCOVERY_RANGE:-LOCALHOST}
    exec python -m hrl_search_tools.leader_load "$@" ;;
  faults)
    shift
    export ROS_AUTOMATIC_DISCOVERY_RANGE=${ROS_AUTOMATIC_DISCOVERY_RANGE:-LOCALHOST}
    exec python -m hrl_search_tools.fault_bench "$@" ;;
  *)
    sed -n '2,20p' "$0" | sed 's/^# \{0,1\}//' >&2
    exit 2 ;;
esac
