#!/usr/bin/env bash
# Run every test of hrl_search: unit tests of each package, lint (ament_flake8,
# ament_pep257, mypy) and the system tests that start real nodes over DDS.
#
#   scripts/test.sh [pytest args...]      e.g. scripts/test.sh -k heartbeat -x
#
# Installs and builds whatever is missing first (scripts/setup.sh). System tests run on
# their own ROS_DOMAIN_ID with LOCALHOST discovery, so they never hear a demo or a robot:
# each claims an id in 1-100 (a lock in $TMPDIR/hrl_search-domains, held for the test),
# skipping ids another test run holds or a running process of this machine uses.
set -euo pipefail
if [[ ${1:-} == -h || ${1:-} == --help ]]; then
  sed -n '2,10p' "$0" | sed 's/^# \{0,1\}//'; exit 0
fi
source "$(dirname "$0")/lib/env.sh"
cd "$HRL_ROOT"
export ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST
exec python -m pytest -ra "$@"
