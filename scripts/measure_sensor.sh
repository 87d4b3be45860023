#!/usr/bin/env bash
# Measure the camera classifier on fresh PyBullet renders and rewrite the sensor model the
# headless missions draw from (src/hrl_search_core/hrl_search_core/data/sensor_confusion.json).
#
#   scripts/measure_sensor.sh [--seeds N] [--building FILE ...] [--output FILE]
#
# Defaults: 25 seeds of each embedded building (paper, large), written to the file above.
set -euo pipefail
if [[ ${1:-} == -h || ${1:-} == --help ]]; then
  sed -n '2,7p' "$0" | sed 's/^# \{0,1\}//'
  source "$(dirname "$0")/lib/env.sh"
  exec python -m hrl_search_tools.measure_sensor --help
fi
source "$(dirname "$0")/lib/env.sh"
out="$HRL_ROOT/src/hrl_search_core/hrl_search_core/data/sensor_confusion.json"
for arg in "$@"; do [[ $arg == --output ]] && out=""; done
if [[ -n $out ]]; then
  exec python -m hrl_search_tools.measure_sensor --output "$out" "$@"
fi
exec python -m hrl_search_tools.measure_sensor "$@"
