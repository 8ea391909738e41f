# Sourced by scripts/demo.sh and scripts/test.sh: set up (if needed), enter the env.
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bash "$ROOT/scripts/setup.sh"
set +u  # colcon's setup.bash reads unset variables
# shellcheck disable=SC1091
source "$ROOT/env.sh"
set -u
cd "$ROOT"
