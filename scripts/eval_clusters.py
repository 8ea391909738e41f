#!/usr/bin/env python3
"""How well a terrain cluster isolates the rock field, on the NeRF's render.

  scripts/eval_clusters.py [--maps tiny small_rocks_seed0 medium_rocks] [--out docs/results/cluster_iou.json]

For each built map (data/maps/<name>.nerfmap; the site is <name> without a _seed<k>
suffix, a shipped scenario or a generated one in data/scenarios): the top-down render
and feature raster of the NeRF over the region at 1 m, the clusters exactly as the
costmap_updater makes them (config/costmap_updater.yaml's clusters.*), and the IoU
of the best-matching cluster with the simulator's rock-field mask (target >= 0.7).
"""
from __future__ import annotations

import argparse
import json
import re
import sys
import time
from pathlib import Path

import yaml

from nerf_nav.config_utils import from_mapping
from nerf_nav.nerf.map import NerfMap
from nerf_nav.paths import REPO_ROOT, config_dir, scenario_path
from nerf_nav.planning.clusters import ClusterConfig, best_cluster_iou, cell_texture_from_features, segment_terrain
from nerf_nav.sim.scenario import load_scenario
from nerf_nav.sim.world import World


def cluster_config() -> ClusterConfig:
    params = yaml.safe_load((config_dir() / "costmap_updater.yaml").read_text())["costmap_updater"]["ros__parameters"]
    return from_mapping(ClusterConfig, params.get("clusters", {}))


def site_scenario(site: str) -> Path:
    """The scenario file of a site: a shipped one, else a generated one in data/scenarios
    (scripts/make_scenario.py writes those, the experiment's held-out report sites)."""
    generated = REPO_ROOT / "data" / "scenarios" / f"{site}.yaml"
    return generated if generated.is_file() else scenario_path(site)


def evaluate(name: str, config: ClusterConfig) -> dict | None:
    map_path = REPO_ROOT / "data" / "maps" / f"{name}.nerfmap"
    if not map_path.exists():
        print(f"{name}: no map at {map_path} (scripts/build_map.py builds it); skipped")
        return None
    scenario = load_scenario(site_scenario(re.sub(r"_seed\d+$", "", name)))
    truth = World.from_scenario(scenario).ground_truth(1.0)
    nerf = NerfMap.load(map_path)
    r = scenario.region
    t0 = time.perf_counter()
    rgb, depth = nerf.render_top_down(r.x_min, r.y_min, r.x_max, r.y_max, 1.0)
    features = nerf.feature_raster(r.x_min, r.y_min, r.x_max, r.y_max, 1.0)
    labels = segment_terrain(rgb, nerf.feature_config.camera_z_m - depth, 1.0, config,
                             cell_texture=cell_texture_from_features(features))
    return {"scenario": scenario.name, "best_cluster_iou": round(best_cluster_iou(labels, truth.rock_field_mask), 3),
            "n_clusters": int(labels.max()) + 1, "seconds": round(time.perf_counter() - t0, 1),
            "map": str(map_path.relative_to(REPO_ROOT)), "map_hash": nerf.map_hash}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--maps", nargs="+", default=["tiny", "tiny_small_rocks", "small_rocks_seed0", "medium_rocks"],
                    help="map names in data/maps (default: the committed pilot's maps)")
    ap.add_argument("--out", type=Path, default=REPO_ROOT / "docs" / "results" / "cluster_iou.json")
    args = ap.parse_args(argv)
    config = cluster_config()
    results = [r for r in (evaluate(n, config) for n in args.maps) if r is not None]
    for r in results:
        print(f"{r['scenario']:>14}: best-cluster IoU with the rock field {r['best_cluster_iou']:.3f} "
              f"({r['n_clusters']} clusters, {r['seconds']} s)  target >= 0.7")
    if results:
        args.out.parent.mkdir(parents=True, exist_ok=True)
        args.out.write_text(json.dumps(results, indent=1))
    return 0 if results else 1


if __name__ == "__main__":
    sys.exit(main())
