#!/usr/bin/env bash
# One command: set up (if needed), build the two NeRF maps (if missing), run the
# headline experiment (2 scenarios x 5 methods x 10 seeds through the ROS graph,
# 2 runs in parallel), and draw its figures. Results: docs/results/experiment/
# (runs.csv, table.md, per-run summaries, timing.json); figures: docs/images/.
# Resumable: finished runs are skipped.
#   scripts/experiment.sh [run_experiment.py args...]   e.g. scripts/experiment.sh --seeds 3
set -euo pipefail
t_start=$(date +%s)
# shellcheck disable=SC1091
source "$(dirname "${BASH_SOURCE[0]}")/_env.sh"
t_setup=$(date +%s)
out="$ROOT/docs/results/experiment"
python scripts/run_experiment.py --scenarios small_rocks medium_rocks \
  --methods none krr_nerf naive krr_position oracle --seeds 10 --jobs 2 --record-first-seed \
  --out "$out" "$@"
python scripts/plot_experiment.py --results "$out" --out "$ROOT/docs/images"
t_end=$(date +%s)
python - "$out/timing.json" "$((t_setup - t_start))" "$((t_end - t_start))" <<'PY'
import json, sys
path, setup_s, total_s = sys.argv[1], int(sys.argv[2]), int(sys.argv[3])
timing = json.load(open(path))
timing.update(setup_s=setup_s, total_s=total_s)
open(path, "w").write(json.dumps(timing, indent=1) + "\n")
print(f"[experiment.sh] done in {total_s / 60:.1f} min (setup {setup_s} s, maps {timing['maps_s']:.0f} s, "
      f"runs {timing['runs_s']:.0f} s): {path}")
PY
