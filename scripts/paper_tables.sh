#!/usr/bin/env bash
# Print the paper's leader and member cases next to ours; last line is a JSON summary.
set -euo pipefail
source "$(dirname "$0")/lib/env.sh"
exec python -m hrl_search_tools.paper_tables "$@"
