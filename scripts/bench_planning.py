#!/usr/bin/env python3
"""Benchmarks of the planning cores on one CPU core.

Prints markdown tables: stereo costmap ms/frame (320x240) and SGBM depth accuracy on a
rendered rocky scene, KRR update ms (2000 samples, 50k-cell cluster, D = 100), A* ms
on 550x270 and 1000x1000 grids against the heapq reference and scikit-image's
MCP_Geometric, and the cluster IoU of the segmentation methods on synthetic rock fields.

Usage: python scripts/bench_planning.py [--quick] [--sim] [--out docs/results/bench_planning.json]

--out also writes every table with the machine and its load average to a JSON file; the
tables of docs/planning.md are generated from docs/results/bench_planning.json
(scripts/write_results.py). Timings follow the host's load: compare rows of one file.
"""
from __future__ import annotations

import os

for _v in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS", "NUMBA_NUM_THREADS"):
    os.environ.setdefault(_v, "1")

import argparse  # noqa: E402
import contextlib  # noqa: E402
import dataclasses  # noqa: E402
import io  # noqa: E402
import json  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402

import cv2  # noqa: E402
import numpy as np  # noqa: E402
from scipy import ndimage  # noqa: E402

from nerf_nav.machine import machine_description  # noqa: E402
from nerf_nav.planning import astar  # noqa: E402
from nerf_nav.planning.clusters import ClusterConfig, best_cluster_iou, segment_terrain  # noqa: E402
from nerf_nav.planning.global_costmap import GlobalCostmapConfig, GlobalCostmapUpdater  # noqa: E402
from nerf_nav.planning.grid import Grid2D  # noqa: E402
from nerf_nav.planning.stereo_costmap import StereoCostmap, StereoCostmapConfig  # noqa: E402

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))  # the synthetic scenes are test support
from support.reference_solvers import plan_reference  # noqa: E402
from support.planning_synthetic import (TEXTURE_LED_CLUSTERS, Terrain, add_rocks, random_texture,  # noqa: E402
                                        render_stereo, rock_field_scene)

DEFAULT_LABEL = "default (k=4; w albedo/texture/slope/rough 0.1/0.3/0.3/1)"
TEXTURE_LED_LABEL = "texture-led (k=3; w 0.3/1/0.5/0.3)"

cv2.setNumThreads(1)


def _best_ms(fn, repeat: int) -> tuple[float, object]:
    best, out = float("inf"), None
    for _ in range(repeat):
        t = time.perf_counter()
        out = fn()
        best = min(best, time.perf_counter() - t)
    return best * 1e3, out


def rocky_terrain(rng: np.random.Generator) -> tuple[Terrain, np.ndarray]:
    res = 0.05
    n = 1000  # 50 m x 50 m
    base = ndimage.gaussian_filter(rng.standard_normal((n, n)), 100) * 20.0
    field = np.zeros((n, n), bool)
    field[:, 500:] = True  # rocks from 0 m ahead onward... everywhere ahead of the rover
    hgt = add_rocks(base, rng, res, field, 150, (0.1, 0.4), (0.2, 0.5))
    return Terrain(hgt, random_texture(rng, (n, n), 1.0), res, -25.0, -25.0), hgt - base


def bench_stereo(repeat: int) -> dict:
    rng = np.random.default_rng(0)
    terrain, rock_h = rocky_terrain(rng)
    s = render_stereo(terrain, (0.0, 0.0, 0.0), step_m=0.05)
    print("\n## Stereo costmap (320x240 rendered rocky regolith, one core)\n")
    print("| SGBM setting | disparity ms | points ms | grid ms | total ms | valid px | median rel depth err | p95 |")
    print("|---|---|---|---|---|---|---|---|")
    true = s["depth_left"]
    figures = {}
    for label, kw in [("default (hh, block 5)", {}), ("mode sgbm (5 paths)", dict(sgbm_mode="sgbm")), ("block 3", dict(sgbm_block_size=3)),
                      ("block 9", dict(sgbm_block_size=9)), ("mode 3way", dict(sgbm_mode="3way")),
                      ("no speckle filter", dict(sgbm_speckle_window_size=0)),
                      ("uniqueness 0", dict(sgbm_uniqueness_ratio=0))]:
        sc = StereoCostmap(StereoCostmapConfig(**kw))
        t_d, d = _best_ms(lambda: sc.disparity(s["left"], s["right"]), repeat)
        t_p, pts = _best_ms(lambda: sc.points_from_disparity(d, s["K"], s["baseline_m"], s["T_base_cam"]), repeat)
        t_g, _ = _best_ms(lambda: sc.grid_from_points(pts), repeat)
        t_all, _ = _best_ms(lambda: sc.compute(s["left"], s["right"], s["K"], s["baseline_m"], s["T_base_cam"]), repeat)
        ok = (d > 0) & np.isfinite(true) & (true < sc.config.max_depth_m)
        ok[:, : sc.config.sgbm_num_disparities] = False
        rel = np.abs(s["K"][0, 0] * s["baseline_m"] / d[ok] - true[ok]) / true[ok]
        frac = ok.sum() / max(1, (np.isfinite(true) & (true < sc.config.max_depth_m))[:, 64:].sum())
        print(f"| {label} | {t_d:.1f} | {t_p:.1f} | {t_g:.1f} | {t_all:.1f} | {frac:.2f} | {np.median(rel):.4f} | "
              f"{np.percentile(rel, 95):.4f} |")
        if not kw:
            figures = {"stereo_total_ms": round(t_all, 2), "stereo_median_rel_err": round(float(np.median(rel)), 5),
                       "stereo_p95_rel_err": round(float(np.percentile(rel, 95)), 5)}
    return figures


def bench_krr(repeat: int) -> dict:
    rng = np.random.default_rng(1)
    h, w, d = 270, 550, 100
    labels = np.zeros((h, w), np.int32)
    labels[:, 180:] = 1  # cluster 1: 270 x 370 = 99,900 cells; cluster 0: 48,600
    labels[:, 365:] = 2  # cluster 1 is now 270 x 185 = 49,950 cells (~50k)
    feats = rng.uniform(0, 1, (h, w, d)).astype(np.float32)
    prior = Grid2D(np.full((h, w), 0.05, np.float32), 1.0)
    up = GlobalCostmapUpdater(GlobalCostmapConfig(), prior, labels, feats)
    n_cells = int((labels == 1).sum())

    def one():
        ii = rng.integers(0, h, 2000)
        jj = rng.integers(180, 365, 2000)
        xy = np.stack([jj + 0.5, ii + 0.5], 1)
        return up.update(xy, rng.uniform(0, 5, 2000))

    one()
    t, r = _best_ms(one, repeat)
    hist = up._history[1][0].size
    print("\n## KRR global update (one core)\n")
    print("| samples | cluster cells | D | history cells | update ms |")
    print("|---|---|---|---|---|")
    print(f"| 2000 | {n_cells} | {d} | {hist} | {t:.1f} |")
    return {"krr_update_ms": round(t, 2)}


def _astar_case(kind: str, shape: tuple[int, int], rng: np.random.Generator):
    h, w = shape
    if kind == "paper":
        # smooth intensity prior in [0, 0.1] and an updated rock-field blob of cost 5, start/goal on the mid line
        d = ndimage.gaussian_filter(rng.random(shape), 3)
        d = 0.1 * (d - d.min()) / (d.max() - d.min())
        yy, xx = np.mgrid[0:h, 0:w]
        d[((xx - w / 2) / (0.12 * w)) ** 2 + ((yy - h / 2) / (0.2 * h)) ** 2 < 1] = 5.0
        s, g = (0.15 * w, h / 2 + 0.5), (0.85 * w, h / 2 + 0.5)
    else:
        d = 0.1 * rng.random(shape)
        d[rng.random(shape) < 0.02] = 10.0
        d[2, 2] = d[h - 3, w - 3] = 0.0
        s, g = (2.5, 2.5), (w - 2.5, h - 2.5)
    return Grid2D(d.astype(np.float32), 1.0), s, g


def bench_astar(repeat: int, reference: bool) -> dict:
    from skimage.graph import MCP_Geometric

    astar.warmup()
    rng = np.random.default_rng(2)
    print("\n## A* (one core)\n")
    print("| grid | scenario | conn | expanded | numba A* ms | heapq A* ms | ratio | MCP_Geometric ms | costs equal |")
    print("|---|---|---|---|---|---|---|---|---|")
    figures = {}
    for shape in [(270, 550), (1000, 1000)]:
        for kind in ("paper", "worst"):
            grid, s, g = _astar_case(kind, shape, rng)
            for conn in (4, 8):
                cfg = astar.AStarConfig(connectivity=conn)
                t_fast, r = _best_ms(lambda: astar.plan(grid, s, g, cfg), repeat)
                if reference:
                    t_ref, rr = _best_ms(lambda: plan_reference(grid, s, g, cfg), 1)
                    ref_s, ratio = f"{t_ref:.0f}", f"{t_ref / t_fast:.0f}x"
                    same = abs(rr.cost - r.cost) <= 1e-9 * r.cost
                else:
                    ref_s, ratio, same = "-", "-", True
                node = astar.node_costs(grid.data, cfg) + cfg.base_cost
                (si, sj), (gi, gj) = [tuple(np.floor(np.array(p)[::-1]).astype(int)) for p in (s, g)]

                def mcp():
                    m = MCP_Geometric(node, fully_connected=(conn == 8))
                    cum, _ = m.find_costs([(si, sj)], [(gi, gj)])
                    return cum[gi, gj]

                t_mcp, c_mcp = _best_ms(mcp, max(1, repeat // 2))
                same = same and abs(c_mcp - r.cost) <= 1e-6 * r.cost
                print(f"| {shape[1]}x{shape[0]} | {kind} | {conn} | {r.expanded} | {t_fast:.1f} | {ref_s} | {ratio} | "
                      f"{t_mcp:.1f} | {same} |")
                figures[f"astar_{shape[1]}x{shape[0]}_{kind}_{conn}"] = {
                    "ms": round(t_fast, 2), "mcp_ms": round(t_mcp, 2), "costs_equal": bool(same),
                    "heapq_ratio": round(t_ref / t_fast, 1) if reference else None}
    return figures


def bench_clusters() -> None:
    print("\n## Cluster IoU with the rock-field mask (synthetic 550x270 m scenes, 2 m cells)\n")
    scenes = [("medium rocks seed 0", rock_field_scene(np.random.default_rng(0))),
              ("medium rocks seed 1", rock_field_scene(np.random.default_rng(1))),
              ("medium rocks seed 2", rock_field_scene(np.random.default_rng(2))),
              ("small rocks seed 3", rock_field_scene(np.random.default_rng(3), rock_h_m=(0.1, 0.2)))]
    cfgs = [(DEFAULT_LABEL, ClusterConfig()), (TEXTURE_LED_LABEL, TEXTURE_LED_CLUSTERS),
            ("kmeans sigma 5 m, w_albedo 1, w_rough 1", ClusterConfig(w_albedo=1.0, w_rough=1.0, feature_sigma_m=5.0)),
            ("kmeans k=2", ClusterConfig(n_clusters=2)),
            ("kmeans k=4", ClusterConfig(n_clusters=4)),
            ("kmeans sigma 5 m", ClusterConfig(feature_sigma_m=5.0)),
            ("kmeans no split", ClusterConfig(split_connected=False)),
            ("felzenszwalb scale 1000 sigma 3 m", ClusterConfig(method="felzenszwalb", feature_sigma_m=3.0)),
            ("felzenszwalb scale 1000 sigma 5 m", ClusterConfig(method="felzenszwalb", feature_sigma_m=5.0))]
    print("| method | input | " + " | ".join(n for n, _ in scenes) + " | min | ms |")
    print("|---|---|" + "---|" * (len(scenes) + 2))
    for name, cfg in cfgs:
        for use_tex in (False, True):
            ious, t = [], 0.0
            for _, sc in scenes:
                t0 = time.perf_counter()
                lab = segment_terrain(sc.rgb, sc.height_m, sc.resolution_m, cfg,
                                      cell_texture=sc.cell_texture if use_tex else None)
                t += time.perf_counter() - t0
                ious.append(best_cluster_iou(lab, sc.rock_mask))
            inp = "+ sub-cell texture" if use_tex else "render only"
            print(f"| {name} | {inp} | " + " | ".join(f"{v:.3f}" for v in ious) +
                  f" | {min(ious):.3f} | {t / len(scenes) * 1e3:.0f} |")


def bench_sim_accuracy() -> None:
    """Stereo costmap accuracy on the project's simulator (needs its EGL renderer)."""
    import math

    from nerf_nav.eval.perception import auc
    from nerf_nav.sim import Simulation, World, load_scenario
    from nerf_nav.planning.stereo_costmap import grid_to_map, hazard_precision_recall

    root = __import__("pathlib").Path(__file__).resolve().parents[1]
    poses = [(250, 150, 0.0), (258, 150, 0.0), (262, 130, 0.3), (262, 170, -0.3), (340, 150, math.pi),
             (300, 80, math.pi / 2), (200, 150, 0.0)]
    print("\n## Stereo costmap vs simulator truth (7 frames per scenario around the rock field)\n")
    print("| scenario | SGBM | median rel depth err | p95 | lethal precision | lethal recall | lethal share | known cells | "
          "field cost mean | outside cost mean | field-vs-outside AUC | ms/frame |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|")
    for name in ("medium_rocks", "small_rocks"):
        sc = load_scenario(str(root / "ros_ws" / "src" / "nerf_nav" / "config" / "scenarios" / f"{name}.yaml"))
        world = World.from_scenario(sc)
        gt = world.ground_truth(1.0)
        frames = []
        for x, y, yaw in poses:
            sim = Simulation(dataclasses.replace(sc, start=dataclasses.replace(sc.start, x=float(x), y=float(y),
                                                                                yaw_rad=float(yaw))), world=world)
            frames.append(sim.sensor_frame())
            sim.close()
        for label, kw in [("default", {}), ("64 disparities", dict(sgbm_num_disparities=64)),
                          ("mode sgbm", dict(sgbm_mode="sgbm")), ("mode 3way", dict(sgbm_mode="3way"))]:
            core = StereoCostmap(StereoCostmapConfig(**kw))
            errs, fin, fout, tms = [], [], [], []
            tp = n_flag = n_true = n_known = 0
            for f in frames:
                k = np.asarray(f.left_info["K"], float).reshape(3, 3)
                b = float(f.left_info["baseline_m"])
                t0 = time.perf_counter()
                d = core.disparity(f.left_rgb, f.right_rgb)
                grid = core.grid_from_points(core.points_from_disparity(d, k, b, f.base_to_left))
                tms.append(time.perf_counter() - t0)
                true = f.left_depth
                with np.errstate(divide="ignore", invalid="ignore"):
                    ok = (d > 0) & np.isfinite(true) & (true < core.config.max_depth_m)
                    rel = np.abs(k[0, 0] * b / d[ok] - true[ok]) / true[ok]
                errs.append(rel)
                gm = grid_to_map(grid, f.pose[0], f.pose[1], f.pose[3])
                c = gm.cell_centers_map()
                haz = gt.lookup(gt.rock_mask.astype(float), c[..., 0], c[..., 1], 0.0) > 0.5
                fld = gt.lookup(gt.rock_field_mask.astype(float), c[..., 0], c[..., 1], 0.0) > 0.5
                known = np.isfinite(gm.data)
                p, r, nk = hazard_precision_recall(gm, haz, core.config.lethal_cost)
                flagged = known & (gm.data >= core.config.lethal_cost)
                tp += int((flagged & haz).sum())
                n_flag += int(flagged.sum())
                n_true += int((known & haz).sum())
                n_known += nk
                fin.append(gm.data[known & fld])
                fout.append(gm.data[known & ~fld])
            e = np.concatenate(errs)
            fin_a, fout_a = np.concatenate(fin), np.concatenate(fout)
            prec = f"{tp / n_flag:.2f}" if n_flag else "-"
            rec = f"{tp / n_true:.2f}" if n_true else "- (no hazard)"
            print(f"| {name} | {label} | {np.median(e):.4f} | {np.percentile(e, 95):.3f} | {prec} | {rec} | "
                  f"{n_flag / max(n_known, 1):.3f} | {n_known} | "
                  f"{fin_a.mean():.2f} | {fout_a.mean():.2f} | {auc(fin_a, fout_a):.2f} | {np.median(tms) * 1e3:.0f} |")


def bench_sim_clusters() -> None:
    """Cluster IoU with the simulator's rock-field mask on a 0.1 m/px top-down render (1 m cells)."""
    from nerf_nav.eval.nadir import top_down_render
    from nerf_nav.planning.clusters import cell_texture_from_fine
    from nerf_nav.sim import World, load_scenario

    root = __import__("pathlib").Path(__file__).resolve().parents[1]
    cfgs = [(DEFAULT_LABEL, ClusterConfig()), (TEXTURE_LED_LABEL, TEXTURE_LED_CLUSTERS),
            ("k=2", ClusterConfig(n_clusters=2)), ("k=4", ClusterConfig(n_clusters=4)),
            ("w_albedo 1, w_rough 1", ClusterConfig(w_albedo=1.0, w_rough=1.0)),
            ("sigma 5 m", ClusterConfig(feature_sigma_m=5.0)),
            ("felzenszwalb", ClusterConfig(method="felzenszwalb", feature_sigma_m=3.0))]
    print("\n## Cluster IoU on the simulator (top-down render 0.1 m/px -> 1 m cells)\n")
    print("| scenario | config | IoU, 1 m render only | IoU, + sub-cell texture |")
    print("|---|---|---|---|")
    for name in ("medium_rocks", "small_rocks"):
        sc = load_scenario(str(root / "ros_ws" / "src" / "nerf_nav" / "config" / "scenarios" / f"{name}.yaml"))
        world = World.from_scenario(sc)
        gt = world.ground_truth(1.0)
        rgb, hgt = top_down_render(world, sc.region)
        f = 10  # 0.1 m pixels per 1 m cell
        hc, wc = gt.shape
        rgb_c = (rgb.astype(np.float32) / 255.0)[: hc * f, : wc * f].reshape(hc, f, wc, f, 3).mean(axis=(1, 3))
        h_c = hgt[: hc * f, : wc * f].reshape(hc, f, wc, f).mean(axis=(1, 3))
        tex = cell_texture_from_fine(rgb[: hc * f, : wc * f].astype(np.float32).mean(axis=2) / 255.0, f)
        for label, cfg in cfgs:
            plain = best_cluster_iou(segment_terrain(rgb_c, h_c, 1.0, cfg), gt.rock_field_mask)
            fine = best_cluster_iou(segment_terrain(rgb_c, h_c, 1.0, cfg, cell_texture=tex), gt.rock_field_mask)
            print(f"| {name} | {label} | {plain:.3f} | {fine:.3f} |")


class _Tee(io.TextIOBase):
    """stdout that is also kept: the printed tables go to the result file as they are."""

    def __init__(self, *streams):
        self.streams = streams

    def write(self, text: str) -> int:
        for stream in self.streams:
            stream.write(text)
        return len(text)

    def flush(self) -> None:
        for stream in self.streams:
            stream.flush()


def _run(tables: dict, figures: dict, name: str, fn, *args) -> None:
    buf = io.StringIO()
    with contextlib.redirect_stdout(_Tee(sys.stdout, buf)):
        figures.update(fn(*args) or {})
    tables[name] = buf.getvalue().strip() + "\n"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="fewer repeats, no heapq reference on 1000x1000")
    ap.add_argument("--skip", nargs="*", default=[], choices=["stereo", "krr", "astar", "clusters"])
    ap.add_argument("--sim", action="store_true", help="also measure the stereo costmap on the simulator (EGL)")
    ap.add_argument("--out", type=Path, help="also write the tables, machine and load to this JSON file")
    args = ap.parse_args(argv)
    repeat = 3 if args.quick else 10
    load_start = os.getloadavg()[0]
    tables: dict[str, str] = {}
    figures: dict = {}
    if "stereo" not in args.skip:
        _run(tables, figures, "stereo", bench_stereo, repeat)
    if "krr" not in args.skip:
        _run(tables, figures, "krr", bench_krr, repeat)
    if "astar" not in args.skip:
        _run(tables, figures, "astar", bench_astar, repeat, not args.quick)
    if "clusters" not in args.skip:
        _run(tables, figures, "clusters", bench_clusters)
    if args.sim:
        _run(tables, figures, "sim_accuracy", bench_sim_accuracy)
        _run(tables, figures, "sim_clusters", bench_sim_clusters)
    if args.out is not None:
        flags = " ".join([a for a, on in (("--quick", args.quick), ("--sim", args.sim)) if on]
                         + (["--skip " + " ".join(args.skip)] if args.skip else []))
        record = {"command": f"python scripts/bench_planning.py {flags} --out {args.out}".replace("  ", " "),
                  "repeat": repeat, "machine": machine_description(), "threads": 1,
                  "load_avg_1min": [round(load_start, 2), round(os.getloadavg()[0], 2)], "figures": figures,
                  "tables": tables}
        args.out.parent.mkdir(parents=True, exist_ok=True)
        args.out.write_text(json.dumps(record, indent=1) + "\n")
        print(f"\nwrote {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
