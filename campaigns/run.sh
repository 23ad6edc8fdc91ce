#!/usr/bin/env bash
# Runs a reproduction campaign (campaigns/NAME.toml) and keeps each point's
# summary in campaigns/results/NAME/ (see campaigns/run.py --help):
#   campaigns/run.sh flowline
set -euo pipefail
cd "$(dirname "$0")/.."
[[ "${CHUTE_SKIP_BUILD:-}" == 1 ]] || ./deploy/build.sh >&2
exec /usr/bin/python3 campaigns/run.py "$@"
