#!/usr/bin/env bash
# One command: set up (if needed) and run the whole test suite.
#   scripts/test.sh [pytest args...]
# Exit status is pytest's, except that "no tests collected" (5) is a failure too.
set -euo pipefail
# shellcheck disable=SC1091
source "$(dirname "${BASH_SOURCE[0]}")/_env.sh"
status=0
python -m pytest "$@" || status=$?
if [ "$status" -eq 5 ]; then
  echo "test.sh: pytest collected no tests: failing" >&2
  exit 1
fi
exit "$status"
