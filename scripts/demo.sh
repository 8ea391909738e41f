#!/usr/bin/env bash
# One command: set up (if needed) and run the main demo, the paper's mission on
# the small-rocks site with NeRF-map replanning (builds the NeRF map on first use).
#   scripts/demo.sh [launch.py args...]     e.g. scripts/demo.sh --scenario tiny.yaml
set -euo pipefail
# shellcheck disable=SC1091
source "$(dirname "${BASH_SOURCE[0]}")/_env.sh"
if [ "$#" -eq 0 ]; then
  set -- --scenario small_rocks.yaml --method krr_nerf
fi
exec python scripts/launch.py "$@"
