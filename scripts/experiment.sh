#!/usr/bin/env bash
# One command: set up (if needed), then run an experiment spec end to end on a Dask
# cluster: generated sites, missing NeRF maps, every run, the tables and the figures.
# Results: the spec's `out` (runs.csv, table.md, table.json, per-run summaries,
# timing.json with runs per core-hour); figures: docs/images/ for the default spec,
# <out>/images/ for the others. Resumable: finished runs are skipped.
#   scripts/experiment.sh [SPEC] [run_experiment.py args...]
#   scripts/experiment.sh                       # config/experiments/default.yaml, LocalCluster of 2 workers
#   scripts/experiment.sh quick                 # the tiny sites (minutes)
#   scripts/experiment.sh full --scheduler tcp://HOST:8786   # on a running Dask cluster
set -euo pipefail
t_start=$(date +%s)
spec=default
if [ $# -gt 0 ] && [ "${1#-}" = "$1" ]; then
  spec=$1
  shift
fi
# shellcheck disable=SC1091
source "$(dirname "${BASH_SOURCE[0]}")/_env.sh"
t_setup=$(date +%s)
out=$(python scripts/run_experiment.py --spec "$spec" "$@" --print-out)
status=0
python scripts/run_experiment.py --spec "$spec" "$@" || status=$?
python scripts/plot_experiment.py --results "$out" || status=$?
t_end=$(date +%s)
python - "$out/timing.json" "$((t_setup - t_start))" "$((t_end - t_start))" <<'PY'
import json, os, sys, time
path, setup_s, total_s = sys.argv[1], int(sys.argv[2]), int(sys.argv[3])
if not os.path.exists(path) or os.path.getmtime(path) < time.time() - (total_s - setup_s) - 5:
    print(f"[experiment.sh] nothing was run; {path} kept")
    sys.exit(0)
timing = json.load(open(path))
timing.update(setup_s=setup_s, total_s=total_s)
open(path, "w").write(json.dumps(timing, indent=1) + "\n")
print(f"[experiment.sh] {timing['spec']} done in {total_s / 60:.1f} min (setup {setup_s} s, sweep "
      f"{timing['sweep_s']:.0f} s: {len(timing['maps_built'])} maps, {timing['runs_done']} runs, "
      f"{timing['runs_per_core_hour']} runs per core-hour): {path}")
PY
exit $status
