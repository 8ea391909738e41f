#!/usr/bin/env python3
"""Figures of an experiment, from scripts/run_experiment.py's output.

  scripts/plot_experiment.py [--results docs/results/experiment] [--out DIR]

--out defaults to docs/images for docs/results/experiment (the default spec's
figures in README) and to <results>/images for any other results directory.

Writes, per scenario, experiment_paths_<scenario>.png (driven paths of every
method and seed over the top-down view, rock field outlined, like the paper's
path figure); experiment_costmap_<scenario>.png (global costmap before / after
the update, from the recorded bag of the first seed's krr_nerf run, if recorded);
and experiment_bars.png (the table as bar charts; success with its Wilson 95 % interval).
"""
from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from nerf_nav.experiment.aggregate import aggregate, read_csv  # noqa: E402
from nerf_nav.experiment.spec import run_name  # noqa: E402
from nerf_nav.paths import REPO_ROOT, recorded_scenario  # noqa: E402

DEFAULT_RESULTS = REPO_ROOT / "docs" / "results" / "experiment"

COLORS = {"none": "tab:red", "krr_nerf": "tab:green", "krr_nerf_position": "tab:olive", "naive": "tab:orange", "krr_position": "tab:purple",
          "oracle": "tab:blue"}


def _scenario_file(rows: list[dict]) -> Path:
    recorded = next((row["scenario_file"] for row in rows if row.get("scenario_file")), None)
    return recorded_scenario(recorded, rows[0]["scenario"])


def _summaries(results: Path, rows: list[dict]):
    for row in rows:
        name = run_name(row["scenario"], row.get("map_seed"), row["method"], row["seed"])
        f = results / "runs" / name / "summary.json"
        if f.exists():
            yield f.parent, json.loads(f.read_text())


def _scenario_background(scenario_file: Path):
    from nerf_nav.sim.scenario import load_scenario
    from nerf_nav.sim.world import World

    scenario = load_scenario(scenario_file)
    truth = World.from_scenario(scenario).ground_truth(1.0)
    return scenario, truth


def plot_paths(results: Path, out: Path, scenario_name: str, rows: list[dict]) -> Path:
    scenario, truth = _scenario_background(_scenario_file(rows))
    r = scenario.region
    fig, ax = plt.subplots(figsize=(10, 5.5))
    ax.imshow(truth.top_down_rgb, origin="lower", extent=(r.x_min, r.x_max, r.y_min, r.y_max))
    ax.contour(np.linspace(r.x_min, r.x_max, truth.shape[1]), np.linspace(r.y_min, r.y_max, truth.shape[0]),
               truth.rock_field_mask.astype(float), levels=[0.5], colors="yellow", linewidths=1.5)
    seen = set()
    for _, s in _summaries(results, rows):
        traj = np.asarray(s.get("trajectory") or [], dtype=float).reshape(-1, 3)
        if not len(traj):
            continue
        label = s["method"] if s["method"] not in seen else None
        seen.add(s["method"])
        ax.plot(traj[:, 1], traj[:, 2], color=COLORS.get(s["method"], "k"), lw=1.2, alpha=0.8, label=label)
        if s.get("stuck"):
            ax.plot(traj[-1, 1], traj[-1, 2], "x", color=COLORS.get(s["method"], "k"), ms=8, mew=2)
    ax.plot(scenario.start.x, scenario.start.y, "wo", ms=8)
    ax.plot(scenario.goal[0], scenario.goal[1], "w*", ms=14)
    ax.set(xlabel="x east [m]", ylabel="y north [m]",
           title=f"{scenario_name}: driven paths (x = stuck), rock field in yellow")
    ax.legend(loc="upper left", fontsize=8)
    path = out / f"experiment_paths_{scenario_name}.png"
    fig.savefig(path, dpi=110, bbox_inches="tight")
    plt.close(fig)
    return path


def plot_costmap(results: Path, out: Path, scenario_name: str, rows: list[dict]) -> Path | None:
    bags = [d / "bag" for d, _ in _summaries(results, [r for r in rows if r["method"] == "krr_nerf"])
            if (d / "bag" / "metadata.yaml").exists()]
    if not bags:
        return None
    from nerf_nav.bag.reader import iter_messages

    grids = [m for _, _, m in iter_messages(bags[0], ["/global_costmap"])]
    plans = [m for _, _, m in iter_messages(bags[0], ["/plan"]) if m.poses]
    if len(grids) < 2:
        return None
    fig, axes = plt.subplots(1, 2, figsize=(12, 3.6))
    for ax, grid, plan, title in ((axes[0], grids[0], plans[0] if plans else None, "prior (before)"),
                                  (axes[1], grids[-1], plans[-1] if plans else None, "after the last update")):
        a = np.asarray(grid.data, dtype=np.int8).reshape(grid.info.height, grid.info.width).astype(float)
        a[a < 0] = np.nan
        x0, y0, res = grid.info.origin.position.x, grid.info.origin.position.y, grid.info.resolution
        im = ax.imshow(a, origin="lower", cmap="magma", vmin=0, vmax=100,
                       extent=(x0, x0 + res * grid.info.width, y0, y0 + res * grid.info.height))
        if plan is not None:
            xy = np.array([[p.pose.position.x, p.pose.position.y] for p in plan.poses])
            ax.plot(xy[:, 0], xy[:, 1], "c-", lw=1.5)
        ax.set_title(f"{scenario_name}: global costmap, {title}")
    fig.colorbar(im, ax=axes, label="OccupancyGrid cost (100 = lethal)")
    path = out / f"experiment_costmap_{scenario_name}.png"
    fig.savefig(path, dpi=110, bbox_inches="tight")
    plt.close(fig)
    return path


def plot_bars(table: list[dict], out: Path) -> Path:
    metrics = [("success_rate", "success rate"), ("true_cost", "true path cost"),
               ("perceived_cost", "perceived cost"), ("collisions", "collisions"), ("distance_m", "distance [m]"),
               ("time_s", "time [s]")]
    scenarios = sorted({e["scenario"] for e in table})
    methods = [m for m in COLORS if any(e["method"] == m for e in table)]
    fig, axes = plt.subplots(1, len(metrics), figsize=(3.2 * len(metrics), 3.4))
    width = 0.8 / max(1, len(methods))
    for ax, (key, label) in zip(axes, metrics):
        for k, method in enumerate(methods):
            vals, errs = [], []
            for s in scenarios:
                e = next((e for e in table if e["scenario"] == s and e["method"] == method), None)
                if e is None:
                    vals.append(np.nan)
                    errs.append((0.0, 0.0))
                elif key == "success_rate":  # the Wilson 95 % interval
                    vals.append(e[key])
                    errs.append((e[key] - e["success_ci_low"], e["success_ci_high"] - e[key]))
                else:
                    vals.append(e[f"{key}_mean"])
                    errs.append((e[f"{key}_std"], e[f"{key}_std"]))
            ax.bar(np.arange(len(scenarios)) + k * width, vals, width, yerr=np.array(errs, dtype=float).T,
                   color=COLORS[method], label=method, capsize=2)
        ax.set_xticks(np.arange(len(scenarios)) + 0.4 - width / 2, scenarios, fontsize=8)
        ax.set_title(label, fontsize=9)
    axes[0].legend(fontsize=7)
    path = out / "experiment_bars.png"
    fig.savefig(path, dpi=110, bbox_inches="tight")
    plt.close(fig)
    return path


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--results", type=Path, default=DEFAULT_RESULTS)
    ap.add_argument("--out", type=Path, help="figure directory (default: see above)")
    args = ap.parse_args(argv)
    if args.out is None:
        same = args.results.resolve() == DEFAULT_RESULTS.resolve()
        args.out = REPO_ROOT / "docs" / "images" if same else args.results / "images"
    rows = read_csv(args.results / "runs.csv")
    if not rows:
        print(f"plot_experiment: no runs in {args.results / 'runs.csv'}", file=sys.stderr)
        return 1
    args.out.mkdir(parents=True, exist_ok=True)
    written = [plot_bars(aggregate(rows), args.out)]
    for scenario in sorted({r["scenario"] for r in rows}):
        members = [r for r in rows if r["scenario"] == scenario]
        written.append(plot_paths(args.results, args.out, scenario, members))
        written.append(plot_costmap(args.results, args.out, scenario, members))
    for path in written:
        if path is not None:
            print(f"wrote {path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
