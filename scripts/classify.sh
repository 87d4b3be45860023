#!/usr/bin/env bash
# Classify camera images: scripts/classify.sh IMAGE... (one line per image).
set -euo pipefail
source "$(dirname "$0")/lib/env.sh"
exec python -m member_node.classify_cli "$@"
