"""Generated sections of README.md and docs/*.md: tables written from committed result files.

A generated section sits between two markers in a markdown file:

    <!-- generated:NAME -->
    ...(written by scripts/write_results.py; do not edit)...
    <!-- /generated:NAME -->

`render(NAME, root)` builds the section's body from the result files under `root`
(docs/results/...); `update_text` replaces every section of a text. A unit test
fails when a committed file differs from what this module writes, so a number in a
generated section is always the committed result file's.
"""
from __future__ import annotations

import collections
import functools
import json
import logging
import math
import re
from pathlib import Path

MARK = re.compile(r"(<!-- generated:(?P<name>[a-z0-9_]+) -->\n)(?P<body>.*?)(<!-- /generated:(?P=name) -->)", re.S)


def _json(root: Path, rel: str):
    p = root / rel
    if not p.is_file():
        return None
    return json.loads(p.read_text())


def _num(v, fmt: str) -> str:
    """`v` formatted, or n/a when it is None."""
    return "n/a" if v is None else format(v, fmt)


def _missing(rel: str) -> str:
    return f"_(no result file `{rel}` yet: run the command named above)_\n"


def _section(rel: str):
    """A generated section rendered from the JSON result file `rel` (said to be missing if absent)."""
    def wrap(fn):
        def render_section(root: Path) -> str:
            data = _json(root, rel)
            return _missing(rel) if data is None else fn(data)
        render_section.__name__ = fn.__name__
        return render_section
    return wrap


def auc_with_interval(b: dict, channel: str, digits: int = 2) -> str:
    """'0.86 [0.78, 0.92]': an AUC with its pose-bootstrap interval where perception.json has one."""
    if f"auc_{channel}" not in b:
        return "n/a"
    value = f"{b[f'auc_{channel}']:.{digits}f}"
    ci = b.get(f"auc_{channel}_ci95")
    return value if ci is None else f"{value} [{ci[0]:.2f}, {ci[1]:.2f}]"


@_section("docs/results/perception.json")
def perception(r) -> str:
    lines = []
    if "poses_per_site" in r:
        lines += [f"`docs/results/perception.json`: {r['poses_per_site']} field-edge poses per site (and as many "
                  f"open-ground twins); in brackets the 95 % bootstrap interval over the poses"
                  f" ({r.get('bootstrap_resamples', 'n/a')} resamples).", ""]
    windows = r.get("pooled_windows", [])
    lines += ["| site | set | sun az / el [deg] | band [m] | field / open cells | AUC local cost | AUC geometric only | "
              "AUC contrast only |" + "".join(f" AUC local cost, contrast pooled {k} x {k} |" for k in windows),
              "|---|---|---|---|---|---|---|---|" + "---|" * len(windows)]
    for name, s in r["sites"].items():
        for band, b in s["bands"].items():
            lines.append(f"| {name} | {s['set']} | {s['sun_azimuth_deg']:.0f} / {s['sun_elevation_deg']:.0f} | {band} | "
                         f"{b['n_field']} / {b['n_open']} | "
                         + " | ".join(auc_with_interval(b, ch) for ch in ("cost", "geometric", "contrast",
                                                                          *(f"cost_pool{k}" for k in windows)))
                         + " |")
    lines.append("")
    lines.append("| site | lethal precision / recall within 10 m, geometric | with contrast + step fusion | "
                 "rock cells within 10 m |")
    lines.append("|---|---|---|---|")
    for name, s in r["sites"].items():
        lines.append(f"| {name} | {s['lethal_precision_10m']:.2f} / {s['lethal_recall_10m']:.2f} | "
                     f"{s['fused_lethal_precision_10m']:.2f} / {s['fused_lethal_recall_10m']:.2f} | {s['n_rock_cells_10m']} |")
    return "\n".join(lines) + "\n"


@_section("docs/results/perception.json")
def perception_open_cost(r) -> str:
    """Upper quantiles of the open-ground local cost per site, each cell's own contrast vs pooled."""
    windows = [k for k in r.get("pooled_windows", []) if all(f"open_cost_quantiles_pool{k}" in s
                                                              for s in r["sites"].values())]
    if not all("open_cost_quantiles" in s for s in r["sites"].values()):
        return "_(perception.json predates the open-ground cost quantiles: run the command named above)_\n"
    qs = list(next(iter(r["sites"].values()))["open_cost_quantiles"])
    heads = [f"q{q}, own contrast" for q in qs] + [f"q{q}, pooled {k} x {k}" for k in windows for q in qs]
    lines = ["| site | set | " + " | ".join(heads) + " |", "|---|---|" + "---|" * len(heads)]
    for name, s in r["sites"].items():
        vals = [s["open_cost_quantiles"][q] for q in qs]
        vals += [s[f"open_cost_quantiles_pool{k}"][q] for k in windows for q in qs]
        lines.append(f"| {name} | {s['set']} | " + " | ".join(f"{v:.2f}" for v in vals) + " |")
    return "\n".join(lines) + "\n"


@_section("docs/results/hazard_features.json")
def hazard_features(r) -> str:
    names = list(next(iter(r.values()))["auc"])
    lines = ["| site | map | field / ring cells | " + " | ".join(names) + " |", "|---|---|---|" + "---|" * len(names)]
    for site, s in r.items():
        lines.append(f"| {site} | {s['map_hash']} | {s['n_field']} / {s['n_ring']} | "
                     + " | ".join(f"{s['auc'][n]:.2f}" for n in names) + " |")
    wide = {site: s for site, s in r.items() if "auc_all" in s}
    if wide:
        ratios = sorted({n for s in wide.values() for n in s.get("median_ratio", {})})
        lines += ["", "Field vs every other cell of the map (AUC), and each roughness feature's median in the field "
                  "over its median outside:", "",
                  "| site | map | field / other cells | " + " | ".join(f"AUC {n}" for n in names) + " | "
                  + " | ".join(f"median ratio {n}" for n in ratios) + " |",
                  "|---|---|---|" + "---|" * (len(names) + len(ratios))]
        for site, s in wide.items():
            lines.append(f"| {site} | {s['map_hash']} | {s['n_field']} / {s['n_other']} | "
                         + " | ".join(f"{s['auc_all'][n]:.2f}" for n in names) + " | "
                         + " | ".join(f"{s['median_ratio'][n]:.1f}" if n in s['median_ratio'] else "n/a"
                                      for n in ratios) + " |")
    return "\n".join(lines) + "\n"


def _hazard_bands(r, with_capture: bool = False, band_feature: str = "rough_win") -> str:
    """The roughness features' field vs outside AUC over all cells and within bands of the
    capture's ring coordinate (`eval.hazard.capture_band_aucs`), and `band_feature` band by band;
    with_capture: also each map's capture rings, detail patch and held-out NeRF metrics (from its
    build's metrics file)."""
    names = list(r[0]["matched"]) if r else []
    cap_head, cap_rule = (("capture: pattern, altitudes [m] | detail patch | finest height cell [m] | point prior weight | "
                           "PSNR [dB] | SSIM | median depth error [m] | ", "---|---|---|---|---|---|---|")
                          if with_capture else ("", ""))
    lines = ["| site | map | " + cap_head + "field cells (in the matched bands) | field's ring coordinate | "
             + " | ".join(f"AUC {n}, all cells" for n in names)
             + " | " + " | ".join(f"AUC {n}, band-matched" for n in names) + " |",
             "|---|---|" + cap_rule + "---|---|" + "---|" * (2 * len(names))]
    for m in r:
        cap = ""
        if with_capture:
            c = m.get("capture") or {}
            rings = "/".join(f"{a:g}" for a in c.get("altitudes_m", [])) or "n/a"
            rings = f"{c['pattern']}, {rings}" if c.get("pattern") else rings
            cell = "n/a" if c.get("height_cell_m") is None else f"{c['height_cell_m']:.2f}"
            prior = f"{c.get('point_prior_weight') or 0:g}"
            if c.get("points_image_size"):
                prior += " (points from {}x{} px)".format(*c["points_image_size"])
            detail = c.get("detail_fraction") or 0
            detail = (f"central {100 * detail:.0f} %, {c['detail_color_cell_m']:g} m colour" if detail else "none")
            cap = (f"{rings} | {detail} | {cell} | {prior} | " + ("n/a" if c.get("psnr_db") is None else f"{c['psnr_db']:.2f}") + " | "
                   + ("n/a" if c.get("ssim") is None else f"{c['ssim']:.3f}") + " | "
                   + ("n/a" if c.get("depth_median_ae_m") is None else f"{c['depth_median_ae_m']:.3f}") + " | ")
        rho = "n/a" if not m.get("field_rho") else f"{m['field_rho'][0]:.2f}-{m['field_rho'][1]:.2f}"
        inside = f" ({m['n_field_matched']})" if "n_field_matched" in m else ""
        lines.append(f"| {m['site']} | {m['map_hash']} | {cap}{m['n_field']}{inside} | {rho} | "
                     + " | ".join(f"{m['auc_all'][n]:.2f}" for n in names) + " | "
                     + " | ".join("n/a" if m["matched"][n] is None else f"{m['matched'][n]:.2f}" for n in names) + " |")
    lines += ["", f"`{band_feature}` band by band (medians in m):", "",
              "| site | map | band | field / outside cells | AUC | median in the field | median outside | ratio |",
              "|---|---|---|---|---|---|---|---|"]
    for m in r:
        for b in m["bands"]:
            f, o = b["median_field"][band_feature], b["median_other"][band_feature]
            ratio = f"{f / o:.1f}" if o > 0 else "n/a"
            lines.append(f"| {m['site']} | {m['map_hash']} | {b['lo']:.1f}-{b['hi']:.1f} | {b['n_field']} / {b['n_other']} | "
                         f"{b['auc'][band_feature]:.2f} | {f:.3f} | {o:.3f} | {ratio} |")
    return "\n".join(lines) + "\n"


@_section("docs/results/hazard_bands.json")
def hazard_bands(r) -> str:
    return _hazard_bands(r)


@_section("docs/results/hazard_bands_detail.json")
def hazard_bands_detail(r) -> str:
    """The same on a map with the NeRF's detail patch beside the plain map of its capture and training seed."""
    return _hazard_bands(r, with_capture=True, band_feature="relief_win")


@_section("docs/results/hazard_bands_capture.json")
def hazard_bands_capture(r) -> str:
    """The same on maps of one site built from captures flown with other rings (build_map.py --altitudes)."""
    return _hazard_bands(r, with_capture=True)


@_section("docs/results/surface_points.json")
def surface_points(r) -> str:
    """Points triangulated from each site's capture, read against the truth (`eval.hazard.point_support`)."""
    sig = [b["sigma_below_m"] for b in r["sites"][0]["by_sigma"]] if r["sites"] else []
    lines = ["| site | image size [px] | view pairs | points | median sigma_z [m] | median abs. height error [m] (p90) | within 2 sigma | "
             "field rocks' height [m] | "
             + " | ".join(f"sigma_z < {s:g} m: per field cell / per outside cell" for s in sig) + " |",
             "|---|---|---|---|---|---|---|---|" + "---|" * len(sig)]
    for m in r["sites"]:
        rocks = "n/a" if not m.get("rock_height_m") else f"{m['rock_height_m'][0]:.2f}-{m['rock_height_m'][1]:.2f}"
        size = "x".join(str(v) for v in m["image_size"]) if m.get("image_size") else "n/a"
        lines.append(f"| {m['site']} | {size} | {m['triangulation']['n_pairs']} | {m['n_points']} | {_num(m['median_sigma_z_m'], '.2f')} | "
                     f"{_num(m['abs_error_m']['median'], '.2f')} ({_num(m['abs_error_m']['p90'], '.2f')}) | "
                     f"{_num(m['within_2_sigma'], '.2f')} | "
                     f"{rocks} | "
                     + " | ".join(f"{b['per_field_cell']:.4f} / {b['per_outside_cell']:.4f}" for b in m["by_sigma"]) + " |")
    lines += ["", "By the capture altitude of each point's lower view:", "",
              "| site | image size [px] | altitude [m] | points | median sigma_z [m] | median abs. height error [m] |",
              "|---|---|---|---|---|---|"]
    for m in r["sites"]:
        size = "x".join(str(v) for v in m["image_size"]) if m.get("image_size") else "n/a"
        lines += [f"| {m['site']} | {size} | {g['group']:g} | {g['n_points']} | {g['median_sigma_z_m']:.2f} | "
                  f"{g['median_abs_error_m']:.2f} |" for g in m.get("by_group") or []]
    return "\n".join(lines) + "\n"


@_section("docs/results/route_breakdown.json")
def route_breakdown(r) -> str:
    """Per group (results directory, site, map build) and method: where the true cost came from
    (`scripts/eval_routes.py`, nerf_nav.eval.routes)."""
    lines = ["| results | site | map | method | runs | reached | stopped by a field rock | entered a field | "
             "true cost | path [m] | in a field [m] | terrain cost in fields | terrain cost outside | "
             "closest approach to a field [m] | residual | largest abs. residual |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for g in r["groups"].values():
        for method, m in g["methods"].items():
            lines.append(f"| {g['label']} | {g['scenario']} | {g['map_hash']} | {method} | {m['n']} | {m['reached']} | "
                         f"{m['stuck_on_field_rock']} | {m['entered_field']} | {_num(m['median_true_cost'], '.1f')} | "
                         f"{_num(m['median_path_m'], '.0f')} | {_num(m['median_field_m'], '.1f')} | "
                         f"{_num(m['median_terrain_cost_field'], '.1f')} | {_num(m['median_terrain_cost_outside'], '.1f')} | "
                         f"{_num(m['median_min_field_distance_m'], '.1f')} | {_num(m['median_true_cost_residual'], '+.1f')} | "
                         f"{_num(m['max_abs_true_cost_residual'], '.1f')} |")
    return ("\n".join(lines) + f"\n\n_Counts and medians over each group's terminal runs; `{r['command']}`. The "
            f"trajectory is priced along chords between its recorded poses, every {r['step_m']:g} m; residual = "
            "recorded true cost - (terrain cost + one contact cost per passable rock touched)._\n")


@_section("docs/results/nerf_metrics.json")
def nerf(m) -> str:
    rows = [("PSNR, held-out views", f"{m['psnr_db']:.2f} dB", ">= 28 dB (aim 30)"),
            ("SSIM (Gaussian 11/1.5)", f"{m['ssim']:.3f}", ">= 0.85"),
            ("depth MAE (median) vs true depth", f"{m['depth_mae_m']:.2f} m ({m['depth_median_ae_m']:.2f} m)", ""),
            ("map file", f"{m['model_bytes'] / 1e6:.1f} MB", "<= 32 MB (aim 16)"),
            ("training", f"{m['train_s']:.0f} s, {m['train_steps']} steps", "<= 15 min (aim 10)"),
            ("features of all cells at 1 m", f"{m['features_region_1m_s']:.1f} s ({m['features_region_cells']} cells)",
             "<= 60 s"),
            ("map hash / training seed", f"{m['map_hash']} / {m.get('train_seed', 'n/a')}", "")]
    lines = [f"| {m['scenario']}, {m['n_test_views']} held-out views | measured | target |", "|---|---|---|"]
    lines += [f"| {a} | {b} | {c} |" for a, b, c in rows]
    return "\n".join(lines) + "\n"


@_section("docs/results/cluster_iou.json")
def clusters(rows) -> str:
    lines = ["| site | map | clusters | best-cluster IoU with the rock field (target >= 0.7) |", "|---|---|---|---|"]
    lines += [f"| {r['scenario']} | {r.get('map_hash', r['map'])} | {r['n_clusters']} | {r['best_cluster_iou']:.2f} |"
              for r in rows]
    return "\n".join(lines) + "\n"


@_section("docs/results/bench_sim.json")
def bench_sim(r) -> str:
    threads = f"LP_NUM_THREADS={r['lp_num_threads']}" if r.get("lp_num_threads") else "all rasteriser threads"
    lines = [f"`scripts/bench_sim.py --out docs/results/bench_sim.json` ({r['scenario']}, {r['date']}, {r['cpus']} CPUs, "
             f"{threads}, 1-min load {r['load_1min']}; {r['renderer']}):", "",
             "| what | measured | target |", "|---|---|---|"]
    for label, st in r["stereo"].items():
        lines.append(f"| stereo pair + left depth 320x240, {label} ({r['frames']} frames) | wall median "
                     f"{st['wall_median_ms']:.0f} ms (p90 {st['wall_p90_ms']:.0f}), CPU {st['cpu_median_ms']:.0f} ms "
                     "| <= 100 ms |")
    if "aerial_s" in r:
        lines.append(f"| {r['aerial_images']} aerial images 320x240 incl. PNG + NPY writing | {r['aerial_s']:.1f} s "
                     "| <= 120 s |")
    lines.append(f"| world generation / ground truth at 1 m | {r['world_s']:.2f} s / {r['ground_truth_1m_s']:.2f} s "
                 f"({r['rocks']} rocks) | |")
    lines.append(f"| renderer creation (incl. horizon grids) | {r['renderer_s']:.2f} s | |")
    lines.append(f"| rover physics step | {r['physics_step_ms']:.2f} ms | |")
    return "\n".join(lines) + "\n"


@_section("docs/results/bench_mission.json")
def bench_mission(r) -> str:
    """The whole-mission wall time of the graph alone (scripts/bench_mission.py) against its target."""
    target = r["target_wall_s"]
    first = f"{r['runs'][0]['load_1min_before']:.2f}" if r.get("runs") else "n/a"
    lines = [f"`{r['command']} --out docs/results/bench_mission.json` ({r['date']}, {r['cpus']} CPUs, {r['cpu']}; "
             f"`{r['method']}`, one lockstep run at a time; 1-min load {first} before the first run, later ones "
             "include the previous run's graph):", "",
             f"| site | profile | runs | outcomes | wall time median / max [s] (target <= {target:g}) | frames (median) "
             "| wall per frame [ms] | cycle p95 [ms] |", "|---|---|---|---|---|---|---|---|"]
    for g in r["groups"]:
        verdict = "met" if g["wall_max_s"] <= target else "**missed**"
        outcomes = ", ".join(f"{n} {o}" for o, n in sorted(collections.Counter(g["outcomes"]).items()))
        lines.append(f"| {g['site']} | {g['profile']} | {g['runs']} | {outcomes} | {g['wall_median_s']:.1f} / "
                     f"{g['wall_max_s']:.1f}, {verdict} | {g['frames_median']:.0f} | {g['wall_per_frame_ms']:.0f} | "
                     f"{g['cycle_p95_ms_median']:.0f} |")
    return "\n".join(lines) + "\n"


def _fresh_clone_table(r: dict) -> list[str]:
    load = f"with `{r['load']}` beside each test run" if r.get("load") else "no added load"
    lines = [f"Fresh clones of {r['commit']} ({r['date']}, {r['cpus']} CPUs, {load}; "
             "`scripts/verify_fresh_clone.py`):", "",
             "| command | run | result | time in all (set-up included) | pytest |", "|---|---|---|---|---|"]
    for t in r["test_runs"]:
        verdict = f"{t['passed']} passed, {t['failed']} failed, {t['errors']} errors"
        if t["failures"]:
            verdict += " (" + ", ".join(f"`{f}`" for f in t["failures"]) + ")"
        pytest_s = f"{t['pytest_s'] / 60:.1f} min" if t.get("pytest_s") else "n/a"
        lines.append(f"| `scripts/test.sh` | {t['run']} | {verdict} | {t['total_s'] / 60:.1f} min | {pytest_s} |")
    d = r.get("demo")
    if d:
        verdict = d.get("outcome") or "no summary"
        if d["rc"] == 124:
            verdict += " (killed at the time limit)"
        if d.get("true_cost") is not None:
            verdict += (f": true cost {d['true_cost']:.0f}, {d['collisions']} collisions, {d['distance_m']:.0f} m, "
                        f"{d['time_s']:.0f} s sim time in {d['wall_s']:.0f} s wall, map {d['map_hash']}")
        where = "beside test run 1" if r["test_runs"] else "alone"
        lines.append(f"| `scripts/demo.sh` ({where}) | 1 | {verdict} | {d['total_s'] / 60:.1f} min | |")
    return lines


def fresh_clone(root: Path) -> str:
    """Every docs/results/fresh_clone*.json, one table each, oldest first."""
    files = sorted((root / "docs" / "results").glob("fresh_clone*.json"),
                   key=lambda p: json.loads(p.read_text())["date"])
    if not files:
        return _missing("docs/results/fresh_clone.json")
    lines: list[str] = []
    for p in files:
        lines += _fresh_clone_table(json.loads(p.read_text())) + [""]
    return "\n".join(lines[:-1]) + "\n"


def _targets(rel: str, oracle_rel: str | None = None):
    def render_targets(root: Path) -> str:
        return experiment_targets(root, rel, oracle_rel)
    return render_targets


def experiment_targets(root: Path, rel: str = "docs/results/experiment/runs.csv",
                       oracle_rel: str | None = None) -> str:
    """The method's targets, computed from an experiment's runs.csv (per site: krr_nerf against none
    and the oracle, and the oracle's own true cost and distance against none on the paired runs it has;
    medians over the paired (map, seed) runs, wall time per run).
    oracle_rel: the oracle's runs come from that runs.csv (an experiment without them)."""
    import numpy as np

    from nerf_nav.experiment.aggregate import read_csv

    if not (root / rel).is_file():
        return _missing(rel)
    rows = read_csv(root / rel)
    if oracle_rel is not None and (root / oracle_rel).is_file():
        sites = {r["scenario"] for r in rows}
        rows = [r for r in rows if r["method"] != "oracle"]
        rows += [{**r, "wall_s": math.nan} for r in read_csv(root / oracle_rel)
                 if r["method"] == "oracle" and r["scenario"] in sites]  # their wall times: another sweep's
    lines = ["| site | paired runs | reached: krr_nerf / none | true cost vs none (target <= -70 %); oracle's | "
             "distance vs none (target <= +15 %); oracle's | median collisions (target 0): all rocks / rock-field rocks; oracle's | "
             "true cost / oracle's, seeds both reached (target <= 1.2) | wall time per run, median / max [s] |",
             "|---|---|---|---|---|---|---|---|"]
    for site in sorted({r["scenario"] for r in rows}):
        # a paired run is (map, seed): with several maps per site the same seed runs on each
        by = {(r["method"], (r.get("map_seed"), r["seed"])): r for r in rows if r["scenario"] == site}
        seeds = sorted({seed for (m, seed) in by if m == "krr_nerf" and ("none", seed) in by})
        if not seeds:
            continue
        ours = [by[("krr_nerf", k)] for k in seeds]
        base = [by[("none", k)] for k in seeds]
        mean = lambda rs, key: float(np.mean([r[key] for r in rs]))  # noqa: E731
        cost = 100.0 * (mean(ours, "true_cost") / mean(base, "true_cost") - 1.0)
        dist = 100.0 * (mean(ours, "distance_m") / mean(base, "distance_m") - 1.0)
        # the oracle (the true map, same controller) on the same paired seeds: where it misses a target, the
        # target measures the controller as much as the map
        o_seeds = [k for k in seeds if ("oracle", k) in by]
        oracle = [by[("oracle", k)] for k in o_seeds]
        if o_seeds:
            o_base = [by[("none", k)] for k in o_seeds]
            n = f" ({len(o_seeds)})" if len(o_seeds) < len(seeds) else ""  # on fewer paired runs: say so
            o_cost = f"{100.0 * (mean(oracle, 'true_cost') / mean(o_base, 'true_cost') - 1.0):+.0f} %{n}"
            o_dist = f"{100.0 * (mean(oracle, 'distance_m') / mean(o_base, 'distance_m') - 1.0):+.0f} %{n}"
        else:
            o_cost = o_dist = "n/a"
        # over the seeds both reached: a run stuck early drove less, and so cost less
        both = [k for k in o_seeds if by[("krr_nerf", k)]["reached"] and by[("oracle", k)]["reached"]]
        if both:
            ours_both = mean([by[("krr_nerf", k)] for k in both], "true_cost")
            ratio = f"{ours_both / mean([by[('oracle', k)] for k in both], 'true_cost'):.3f} ({len(both)})"
        else:
            ratio = "n/a"
        walls = [r["wall_s"] for r in rows if r["scenario"] == site and np.isfinite(r["wall_s"])]

        def collisions(rs):
            field = [r["field_collisions"] for r in rs]
            field_txt = f"{float(np.median(field)):.0f}" if rs and all(np.isfinite(field)) else "n/a"
            return f"{float(np.median([r['collisions'] for r in rs])):.0f} / {field_txt}" if rs else "n/a"
        lines.append(f"| {site} | {len(seeds)} | {sum(r['reached'] for r in ours)} / {sum(r['reached'] for r in base)} | "
                     f"{cost:+.0f} %; {o_cost} | {dist:+.0f} %; {o_dist} | {collisions(ours)}; {collisions(oracle)} | "
                     f"{ratio} | {float(np.median(walls)):.0f} / {max(walls):.0f} |")
    return "\n".join(lines) + "\n"


def _across(root: Path, rel_a: str, rel_b: str, label_b: str, pair=None) -> str:
    """Experiment B's runs (runs.csv at rel_b) against A's on the same site, map and seed: per method
    (`compare.across_specs`), or as `pair(rows_a, rows_b, label_b)` compares them."""
    from nerf_nav.experiment.aggregate import comparison_markdown, read_csv
    from nerf_nav.experiment.compare import across_specs

    for rel in (rel_a, rel_b):
        if not (root / rel).is_file():
            return _missing(rel)
    return comparison_markdown((pair or across_specs)(read_csv(root / rel_a), read_csv(root / rel_b), label_b))


#: The detail patch's specs (docs/results/experiment_<spec>), each read against the plain maps' spec whose
#: units it re-runs on patched builds of the same maps.
DETAIL_PATCH_SPECS = {"detail_patch_pilot": "experiment_perception",
                      "detail_patch_pilot_map0": "experiment_perception",
                      "detail_patch_heldout": "experiment_perception_heldout",
                      "detail_patch_heldout_maps12": "experiment_perception_heldout"}
#: Per site, its plain maps' spec and its detail-patch specs, one per sitting (disjoint units of one design,
#: read together as the site's three maps): the tune site medium_rocks maps 1-2, then map 0; the held-out
#: generated_102_medium map 0, then maps 1-2.
DETAIL_PATCH_SITES = {"pilot": ("experiment_perception", ("detail_patch_pilot", "detail_patch_pilot_map0")),
                      "heldout": ("experiment_perception_heldout",
                                  ("detail_patch_heldout", "detail_patch_heldout_maps12"))}

#: Cross-spec sections: name -> (A, B, B's label), each B's runs against A's per method on the same site, map
#: and seed (docs/results/<A>/runs.csv and docs/results/<B>/runs.csv). A pilot is read against the spec or
#: pilot whose values it changes one step from.
ACROSS_SECTIONS = {
    "perception_vs_default": ("experiment", "experiment_perception", "(perception)"),
    "fusion_pilot_vs_perception": ("experiment_perception", "experiment_fusion_pilot", "(fusion)"),
    "pooled_pilot_vs_perception": ("experiment_perception", "experiment_pooled_pilot", "(pooled contrast)"),
    "prior_pilot_vs_pooled": ("experiment_pooled_pilot", "experiment_pooled_prior_pilot", "(pooled, prior q0.975)"),
    "prior_pilot_vs_perception": ("experiment_perception", "experiment_pooled_prior_pilot", "(pooled, prior q0.975)"),
    "backup_pilot_vs_pooled": ("experiment_pooled_pilot", "experiment_pooled_backup_pilot", "(pooled + back-up)"),
    "blocked_pilot_vs_perception": ("experiment_perception", "experiment_blocked_pilot", "(no-progress block)"),
    "blocked_wide_pilot_vs_perception": ("experiment_perception", "experiment_blocked_wide_pilot", "(wide block)"),
    "blocked_wide_pilot_vs_blocked": ("experiment_blocked_pilot", "experiment_blocked_wide_pilot", "(wide block)"),
    "stall_pilot_vs_perception": ("experiment_perception", "experiment_stall_pilot", "(stall-lethal)"),
    "stall_pilot_vs_blocked": ("experiment_blocked_pilot", "experiment_stall_pilot", "(stall-lethal)"),
    "lethal_rule_pilot_vs_perception": ("experiment_perception", "experiment_lethal_rule_pilot", "(lethal rule 0.5)"),
    "field_evidence_pilot_vs_perception": ("experiment_perception", "experiment_field_evidence_pilot",
                                           "(field evidence)"),
    "field_evidence_heldout_vs_perception": ("experiment_perception", "experiment_field_evidence_heldout",
                                             "(field evidence)"),
    "rock_model_pilot_vs_perception": ("experiment_perception", "experiment_rock_model_pilot", "(rock classifier)"),
    "rock_model_heldout_vs_perception": ("experiment_perception", "experiment_rock_model_heldout",
                                         "(rock classifier)"),
    "rock_model_medium_vs_base": ("experiment_rock_model_medium_base", "experiment_rock_model_medium",
                                  "(rock classifier)"),
    "clear_pilot_vs_full": ("experiment_full", "experiment_clear_pilot", "(clear around)"),
    "clear_heldout_vs_full": ("experiment_full", "experiment_clear_heldout", "(clear around)"),
    "full_recheck_vs_full": ("experiment_full", "experiment_full_recheck", "(recheck)"),
    "perception_heldout_vs_full": ("experiment_full", "experiment_perception_heldout", "(perception)"),
    "slow_arc_pilot_vs_perception": ("experiment_perception", "experiment_slow_arc_pilot", "(slow arcs)"),
    "slow_arc_heldout_vs_perception_heldout": ("experiment_perception_heldout", "experiment_slow_arc_heldout",
                                               "(slow arcs)"),
    "slow_arc_medium_heldout_vs_perception_heldout": ("experiment_perception_heldout",
                                                      "experiment_slow_arc_medium_heldout", "(slow arcs)"),
    "nerf_risk_pilot_vs_perception": ("experiment_perception", "experiment_nerf_risk_pilot", "(NeRF risk)"),
    "nerf_risk_pilot_vs_field_evidence": ("experiment_field_evidence_pilot", "experiment_nerf_risk_pilot",
                                          "(NeRF risk)"),
    "nerf_risk_heldout_vs_perception_heldout": ("experiment_perception_heldout", "experiment_nerf_risk_heldout",
                                                "(NeRF risk)"),
    "nerf_risk_heldout_vs_window": ("experiment_field_evidence_map0", "experiment_nerf_risk_heldout", "(NeRF risk)"),
    "field_evidence_map0_vs_perception_heldout": ("experiment_perception_heldout", "experiment_field_evidence_map0",
                                                  "(field evidence)"),
    "field_price_map0_vs_nerf_risk": ("experiment_nerf_risk_heldout", "experiment_field_price_map0",
                                      "(NeRF risk at 9)"),
    "field_price_map0_vs_perception_heldout": ("experiment_perception_heldout", "experiment_field_price_map0",
                                               "(NeRF risk at 9)"),
    "field_price_map0_vs_window": ("experiment_field_price_window_map0", "experiment_field_price_map0",
                                   "(NeRF risk at 9)"),
    "field_price_window_map0_vs_perception_heldout": ("experiment_perception_heldout",
                                                      "experiment_field_price_window_map0", "(window at 9)"),
    "cluster_support_map0_vs_perception_heldout": ("experiment_perception_heldout", "experiment_cluster_support_map0",
                                                   "(cluster support 200)"),
    "field_price_window_map0_vs_field_evidence_map0": ("experiment_field_evidence_map0",
                                                       "experiment_field_price_window_map0", "(window at 9)"),
    "rock_model_sun_medium_vs_rock_model_medium": ("experiment_rock_model_medium", "experiment_rock_model_sun_medium",
                                                   "(sun fit)"),
    "rock_model_sun_medium_vs_base": ("experiment_rock_model_medium_base", "experiment_rock_model_sun_medium",
                                      "(rock classifier, sun fit)"),
    "lethal_memory_pilot_vs_perception": ("experiment_perception", "experiment_lethal_memory_pilot",
                                          "(lethal memory)"),
    "lethal_memory_heldout_vs_perception_heldout": ("experiment_perception_heldout",
                                                    "experiment_lethal_memory_heldout", "(lethal memory)"),
}


def _read_runs(root: Path, rels: tuple[str, ...]) -> list[dict] | str:
    """The rows of the runs.csv files at `rels` (under root) in one list: several specs that cover disjoint
    units of one design (e.g. one site's maps run in two sittings) read as one; a missing file's notice
    instead when one is absent."""
    from nerf_nav.experiment.aggregate import read_csv

    rows = []
    for rel in rels:
        if not (root / rel).is_file():
            return _missing(rel)
        rows += read_csv(root / rel)
    return rows


def _table_against(rel: str | tuple[str, ...], baselines: tuple[str, ...]):
    """A spec's headline table (its runs.csv at rel, or the runs of several at a tuple of them, read as one)
    with each method paired against each of `baselines` present (a pilot of a new variant read against the
    paper's method as well as the control), per site and pooled over each set of several sites."""
    rels = (rel,) if isinstance(rel, str) else tuple(rel)

    def render_table_against(root: Path) -> str:
        from nerf_nav.experiment import stats
        from nerf_nav.experiment.aggregate import aggregate, comparison_groups, markdown_table, terminal

        rows = _read_runs(root, rels)
        if isinstance(rows, str):
            return rows
        return markdown_table(aggregate(rows), [c.as_dict() for c in stats.comparisons(
            terminal(rows), baselines, groups=comparison_groups(rows))])
    return render_table_against


def _against_base(a: str, b: str, label: str, baseline: str = "none"):
    """docs/results/<b>'s methods against docs/results/<a>'s `baseline` runs on the same units."""
    def render_against(root: Path) -> str:
        from nerf_nav.experiment.compare import against_baseline

        return _across(root, f"docs/results/{a}/runs.csv", f"docs/results/{b}/runs.csv", label,
                       functools.partial(against_baseline, baseline=baseline))
    return render_against


def _across_section(name: str, a: str, b: str, label: str):
    def render_across(root: Path) -> str:
        return _across(root, f"docs/results/{a}/runs.csv", f"docs/results/{b}/runs.csv", label)
    render_across.__name__ = name
    return render_across


def field_pricing_table(r, rel: str = "docs/results/field_pricing.json") -> str:
    """Per recorded run: the global map's cost of the rock field against the ring around it
    (scripts/eval_field_pricing.py)."""
    def num(v, fmt=".2f"):
        return "n/a" if v is None or not math.isfinite(v) else format(v, fmt)

    def detour_text(d) -> str:
        if not d:
            return "n/a"
        if d["break_even_premium"] is None:
            return "0 m"
        return f"{d['best_field_m']:.0f} m, +{d['break_even_premium']:.1f}"

    def drop_text(s) -> str:
        d = s.get("largest_drop")
        if not d:
            return "none"
        return (f"{d['t']:.0f} ({num(d.get('rover_field_distance_m'), '.0f')}), {num(d['field_median_before'])} -> "
                f"{num(d['field_median_after'])}, {num(d['auc_before'])} -> {num(d['auc_after'])}")

    lines = [f"`{rel}` (`{r['command']}`): every global costmap of each recorded run, "
             f"field cells against the cells within {r['ring_m']:g} m outside the fields; \"near\" = the frames with "
             f"the rover within {r['near_m']:g} m of a field, medians over them; AUC = P(a field cell costs more than "
             "a ring cell), 0.5 = not told apart. A rock that stops the rover between two frames leaves no frame with "
             "the rover in the field. Keeping out of the field: A* on that frame's map (inflated as the global planner "
             "does) from the rover to the goal, against A* with the field's cells lethal; the break-even premium is "
             "what every field cell would have to cost on top for the two to cost the same (0 m: the best path keeps "
             "out; n/a: no frame or no path).", "",
             "| site | map | method | seed | outcome | frames near / all | first frame with the rover in a field [s] "
             "| near: field / ring median cost | near: AUC field vs ring | near: plan share in a field | last frame "
             "before that (or the last frame): field / ring median, AUC, plan share | largest one-update fall of the field's median: at [s] (rover to field "
             "[m]), median before -> after, AUC before -> after | keeping out of the field, first near frame / last "
             "frame: metres of the best path in the field, break-even premium per field cell |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for run in r["runs"]:
        s = run["summary"]
        m, last = s["near_medians"], s["last_before_entry"] or {}
        entered = "-" if s["entered_field_at_s"] is None else f"{s['entered_field_at_s']:.0f}"
        lines.append(f"| {run['scenario']} | {run['map_hash']} | {run['method']} | {run['seed']} | {run['outcome']} | "
                     f"{s['near_frames']} / {s['frames']} | {entered} | {num(m['field_median'])} / "
                     f"{num(m['ring_median'])} | {num(m['auc_field_vs_ring'])} | {num(m['plan_field_share'])} | "
                     f"{num(last.get('field_median'))} / {num(last.get('ring_median'))}, "
                     f"{num(last.get('auc_field_vs_ring'))}, {num(last.get('plan_field_share'))} | {drop_text(s)} | "
                     f"{detour_text(s.get('detour_at_first_near'))} / {detour_text(s.get('detour_at_last_frame'))} |")
    maps = {}
    for run in r["runs"]:
        if run.get("field_clusters") is not None:
            maps.setdefault((run["scenario"], run["map_hash"]), run["field_clusters"])
    if maps:
        lines += ["", "The terrain clusters of each map (the recorded `/global_costmap/clusters`) that hold at least 5 % "
                  "of the field's cells: each one's share of the field, and in brackets its purity (the share of its "
                  "cells inside the field).", "", "| site | map | clusters holding the field |", "|---|---|---|"]
        for (site, map_hash), comp in maps.items():
            cells = ", ".join(f"{c['share_of_field']:.2f} ({c['purity']:.2f})" for c in comp) or "none"
            lines.append(f"| {site} | {map_hash} | {cells} |")
    return "\n".join(lines) + "\n"


def _field_pricing(rel: str):
    def field_pricing(r) -> str:
        return field_pricing_table(r, rel)
    return _section(rel)(field_pricing)


field_pricing = _field_pricing("docs/results/field_pricing.json")
field_pricing_small = _field_pricing("docs/results/field_pricing_small.json")
field_pricing_price9 = _field_pricing("docs/results/field_pricing_price9.json")


@_section("docs/results/stop_views.json")
def stop_views(r) -> str:
    """Per recorded run a rock stopped: how the last local costmaps saw that rock (scripts/eval_stop_views.py)."""
    def num(v, fmt=".1f"):
        return "-" if v is None or not math.isfinite(v) else format(v, fmt)

    def memory(run) -> str:
        frames = run.get("lethal_memory_frames")
        return "n/a" if frames is None else ("off" if frames == 0 else f"{frames} frames")

    lines = [f"`docs/results/stop_views.json` (`{r['command']}`): the last {r['last']} local costmaps before each "
             "stop, oldest first, each as range to the rock [m] / cost of its cell / largest cost of its 3 x 3 "
             f"neighbourhood (- = not in view; L = lethal, >= {r['lethal_cost']:g}).", "",
             "| site | method | seed | arcs' lethal memory | outcome | rock | the rock in the last frames | seen lethal before the "
             "last frame: frames before, at range [m] |", "|---|---|---|---|---|---|---|---|"]
    for run in r["runs"]:
        if "views" not in run:
            lines.append(f"| {run['scenario']} | {run['method']} | {run['seed']} | {memory(run)} | {run['outcome']} "
                         "| - | - | - |")
            continue
        views = "; ".join(f"{num(v['range_m'])} / {'L' if v['cell_cost'] >= r['lethal_cost'] else num(v['cell_cost'])}"
                          f" / {'L' if v['lethal'] else num(v['neighbourhood_max'])}" for v in run["views"])
        s = run["summary"]
        seen = (f"yes: {s['frames_from_last_lethal_view']}, {num(s['range_at_last_lethal_view_m'])}"
                if s["seen_lethal_before_last"] else "no")
        lines.append(f"| {run['scenario']} | {run['method']} | {run['seed']} | {memory(run)} | {run['outcome']} | "
                     f"{run['rock']} | {views} | {seen} |")
    return "\n".join(lines)


def _without_map_hash(rows: list[dict]) -> list[dict]:
    """Runs with their map hash dropped, so that two builds of one map seed pair (a spec whose maps are another
    model of the same capture and training seed, e.g. the NeRF's detail patch, against the plain maps' runs)."""
    return [{**r, "map_hash": ""} for r in rows]


def _across_builds(rows_a: list[dict], rows_b: list[dict], label_b: str) -> list[dict]:
    """`compare.across_specs` paired by site, map seed and seed across two builds of each map."""
    from nerf_nav.experiment.compare import across_specs

    return across_specs(_without_map_hash(rows_a), _without_map_hash(rows_b), label_b)


def _across_builds_section(a: str, b: str | tuple[str, ...], label: str):
    """docs/results/<b>'s runs (or those of several specs b, read as one) against docs/results/<a>'s on the
    same site, map seed and seed, across two builds of each map."""
    rels_b = tuple(f"docs/results/{name}/runs.csv" for name in ((b,) if isinstance(b, str) else b))

    def render_across_builds(root: Path) -> str:
        from nerf_nav.experiment.aggregate import comparison_markdown

        rows_a, rows_b = _read_runs(root, (f"docs/results/{a}/runs.csv",)), _read_runs(root, rels_b)
        for rows in (rows_a, rows_b):
            if isinstance(rows, str):
                return rows
        return comparison_markdown(_across_builds(rows_a, rows_b, label))
    return render_across_builds


def _detail_patch_sections(spec: str, base: str) -> dict:
    """A detail-patch spec's sections: its table within itself (`krr_nerf` against `krr_position` on the same
    patched maps), its runs against `base`'s across the two builds of each map, and unit by unit."""
    b = f"experiment_{spec}"
    return {spec: _table_against(f"docs/results/{b}/runs.csv", ("krr_position",)),
            f"{spec}_vs_{base.removeprefix('experiment_')}": _across_builds_section(base, b, "(detail patch)"),
            f"{spec}_outcomes": _outcome_pairs(base, b, "(detail patch)", same_build=False)}


def _three_map_sections(base: str, specs: tuple[str, ...]) -> dict:
    """One site's detail-patch specs read as one (its three maps): the table within itself and against
    `base`'s runs, keyed by the suffix of the section name."""
    names = tuple(f"experiment_{spec}" for spec in specs)
    return {"": _table_against(tuple(f"docs/results/{n}/runs.csv" for n in names), ("krr_position",)),
            f"_vs_{base.removeprefix('experiment_')}": _across_builds_section(base, names, "(detail patch)")}


def _outcome_pairs(a: str, b: str, label: str, same_build: bool = True):
    """Each unit's outcome in spec `b` against its outcome in spec `a` (docs/results/<spec>/runs.csv, paired by
    site, map build and seed, per method; with same_build False by site, map seed and seed, across two builds
    of each map): a count per (a outcome, b outcome)."""
    def render_outcome_pairs(root: Path) -> str:
        from nerf_nav.experiment.aggregate import read_csv
        from nerf_nav.experiment.stats import pair_key

        rel_a, rel_b = f"docs/results/{a}/runs.csv", f"docs/results/{b}/runs.csv"
        for rel in (rel_a, rel_b):
            if not (root / rel).is_file():
                return _missing(rel)
        rows_a, rows_b = read_csv(root / rel_a), read_csv(root / rel_b)
        if not same_build:
            rows_a, rows_b = _without_map_hash(rows_a), _without_map_hash(rows_b)
        base = {(r["method"], pair_key(r)): r["outcome"] for r in rows_a}
        pairs = collections.Counter()
        for r in rows_b:
            k = (r["method"], pair_key(r))
            if k in base:
                pairs[(r["method"], base[k], r["outcome"])] += 1
        unit = "map build" if same_build else "map seed, another build of it,"
        lines = [f"Each unit's outcome in `{b}` {label} against the same unit in `{a}` (same site, {unit} and "
                 "seed): how many units went from each outcome to each.", "",
                 f"| method | pairs | outcome in `{a}` | outcome {label} | units |", "|---|---|---|---|---|"]
        for method in sorted({m for m, _, _ in pairs}):
            n = sum(v for (m, _, _), v in pairs.items() if m == method)
            for (m, oa, ob), v in sorted(pairs.items()):
                if m == method:
                    lines.append(f"| {method} | {n} | {oa} | {ob} | {v} |")
        if not pairs:
            lines.append("| - | 0 | - | - | - |")
        return "\n".join(lines)
    return render_outcome_pairs


def exit_failures(root: Path) -> str:
    """Node processes that did not exit 0 at a run's end, over every committed experiment run summary
    (docs/results/experiment*/runs/*/summary.json): per node and exit code, with the run outcomes."""
    from nerf_nav.experiment.runner import read_summary

    files = sorted((root / "docs" / "results").glob("experiment*/runs/*/summary.json"))
    if not files:
        return _missing("docs/results/experiment*/runs/*/summary.json")
    failures: dict[tuple[str, int], list[str]] = {}
    n_runs = n_bad = n_hung = n_with_stages = 0
    for f in files:
        s = read_summary(f.parent)
        if s is None:
            continue
        n_runs += 1
        bad = s.get("exit_failures") or {}
        n_bad += bool(bad)
        n_with_stages += "teardown_hangs" in s
        n_hung += bool(s.get("teardown_hangs"))
        for node, code in bad.items():
            failures.setdefault((node, int(code) if code is not None else -1), []).append(str(s.get("outcome")))
    lines = [f"Committed run summaries under `docs/results/experiment*/runs/`: {n_runs} runs, {n_bad} with a node "
             "that did not exit 0 at the run's end (`exit_failures`; -9 = SIGKILL after the launcher's SIGINT and "
             f"SIGTERM grace periods). {n_with_stages} of the runs were made with the shutdown watchdog; "
             f"{n_hung} of those had a node hung in its DDS teardown after its messages were delivered "
             "(`teardown_hangs`, not failures).", "", "| node | exit code | runs | their outcomes |", "|---|---|---|---|"]
    for (node, code), outcomes in sorted(failures.items()):
        counts = ", ".join(f"{o} {outcomes.count(o)}" for o in sorted(set(outcomes)))
        lines.append(f"| {node} | {code} | {len(outcomes)} | {counts} |")
    if not failures:
        lines.append("| - | - | 0 | - |")
    return "\n".join(lines) + "\n"


#: the see-at-range targets (docs/planning.md): field vs open ground AUC of the local cost out to
#: PERCEPTION_AUC_MAX_RANGE_M, and lethal rock cells within 10 m (sites with rock cells there)
PERCEPTION_AUC_TARGET = 0.80
PERCEPTION_AUC_MAX_RANGE_M = 10.0
LETHAL_PRECISION_TARGET = 0.6
LETHAL_RECALL_TARGET = 0.6


def _band_upper_m(band: str) -> float:
    """"4-7" -> 7.0."""
    return float(band.split("-")[-1])


def _met_missed(items: list[tuple[str, bool, str]]) -> tuple[str, str]:
    """(met, missed) cells: '<k> of <n>: site value, ...' and 'site value, ...'."""
    met = [f"{name} {value}" for name, ok, value in items if ok]
    missed = [f"{name} {value}" for name, ok, value in items if not ok]
    return (f"{len(met)} of {len(items)}" + (": " + ", ".join(met) if met else ""), ", ".join(missed) or "-")


@_section("docs/results/rock_model.json")
def rock_model(r) -> str:
    """The rock classifier against the geometric and the profile's fused rule per site (scripts/bench_rock_model.py)."""
    op, t = r["operating_point"], r["targets"]
    par = ", ".join(f"`{k}` {v:.4g}" for k, v in r["parameters"].items())
    lines = [f"`docs/results/rock_model.json`: cells within 10 m of the rover, {r['poses_per_site']} field-edge poses "
             f"per site and their open-ground twins. Fitted on the train sites ({r['n_train_cells']} cells, "
             f"{r['n_train_rock_cells']} of them rock cells; inputs {', '.join(r['features'])}); operating point: "
             f"precision >= {t['precision']:g} on every train site with rock cells, the best worst-site recall "
             f"(there {op['worst_precision']:.2f} / {op['worst_recall']:.2f}"
             f"{'' if op['met'] else ', precision not reached'}). Parameters: {par}.", "",
             "| site | set | sun elevation [deg] | rule | lethal precision / recall (rock cells) | false marks per "
             "frame: field edge / open ground |", "|---|---|---|---|---|---|"]
    labels = {"geometric": "geometric step", "fused_profile": f"profile fused {tuple(r['profile_rule'])}",
              "rock_model_without_sun": "rock classifier without the sun", "rock_model": "rock classifier"}
    items, items_sunless = [], []
    for name, site in r["sites"].items():
        sun = site.get("sun_elevation_deg")
        sun = "n/a" if sun is None else f"{sun:g}"
        for rule, label in labels.items():
            if rule not in site["rules"]:  # a result file from before the sun input
                continue
            s = site["rules"][rule]
            pr = (f"{s['precision']:.2f} / {s['recall']:.2f} ({s['n_rock_cells']})" if s["n_rock_cells"]
                  else f"- ({s['n_rock_cells']})")
            lines.append(f"| {name} | {site['set']} | {sun} | {label} | {pr} | "
                         f"{s['false_marks_per_field_frame']:.2f} / {s['false_marks_per_open_frame']:.2f} |")
        for rule, out in (("rock_model", items), ("rock_model_without_sun", items_sunless)):
            s = site["rules"].get(rule)
            if s is not None and s["n_rock_cells"] and site["set"] == "report":
                out.append((name, bool(s["precision"] >= t["precision"] and s["recall"] >= t["recall"]),
                            f"{s['precision']:.2f} / {s['recall']:.2f}"))
    met, missed = _met_missed(items)
    lines += ["", f"_The rock classifier against the lethal-rock target on the report sites: met on {met}; missed on "
              f"{missed}._"]
    if items_sunless:
        met0, missed0 = _met_missed(items_sunless)
        lines += ["", f"_Without the sun input (the same fit and rule on the first three inputs; "
                  f"operating point there {r['without_sun']['operating_point']['worst_precision']:.2f} / "
                  f"{r['without_sun']['operating_point']['worst_recall']:.2f}): met on {met0}; missed on {missed0}._"]
    fewer = {k: 0 for k in ("false_marks_per_field_frame", "false_marks_per_open_frame")}
    for key, what in (("rock_model_minus_fused", "the profile's fused rule"),
                      ("rock_model_minus_without_sun", "the classifier without the sun")):
        if not all(key in site for site in r["sites"].values()):
            continue
        lines += ["", f"The classifier minus {what}, with 95 % bootstrap intervals over the poses (a field-edge pose "
                  "and its open-ground twin resampled together); * = the interval excludes 0:", "",
                  "| site | set | precision | recall | false marks / field-edge frame | false marks / open-ground "
                  "frame |", "|---|---|---|---|---|---|"]
        for name, site in r["sites"].items():
            diff = site[key]
            cells = []
            for fig in ("precision", "recall", "false_marks_per_field_frame", "false_marks_per_open_frame"):
                d = diff[fig]
                lo, hi = d["ci95"]
                if not math.isfinite(d["value"]) or (fig in ("precision", "recall")
                                                      and not site["rules"]["rock_model"]["n_rock_cells"]):
                    cells.append("-")  # no rock cells: precision and recall say nothing
                    continue
                sig = math.isfinite(lo) and math.isfinite(hi) and (lo > 0 or hi < 0)
                if key == "rock_model_minus_fused" and fig in fewer and sig and hi < 0:
                    fewer[fig] += 1
                cells.append(f"{d['value']:+.2f} [{lo:+.2f}, {hi:+.2f}]{' *' if sig else ''}")
            lines.append(f"| {name} | {site['set']} | " + " | ".join(cells) + " |")
        if key == "rock_model_minus_fused":
            n = len(r["sites"])
            lines += ["", f"_Significantly fewer false marks than the fused rule: per field-edge frame on "
                      f"{fewer['false_marks_per_field_frame']} of {n} sites, per open-ground frame on "
                      f"{fewer['false_marks_per_open_frame']} of {n}._"]
    return "\n".join(lines)


@_section("docs/results/field_marks.json")
def field_marks(r) -> str:
    """Stereo's lethal-mark density and step ratio at field edges, medium against small rocks
    (scripts/bench_field_marks.py)."""
    cfg = r["stereo_config"]

    def f(v):
        return "n/a" if v is None or not math.isfinite(v) else f"{v:.2f}"

    def q(v):
        return f"{v[0]:.2f} / {v[2]:.2f} / {v[4]:.2f}" if v else "n/a"
    lines = [f"`docs/results/field_marks.json`: {r['poses_per_site']} field-edge poses per site and their open-ground "
             f"twins; stereo with the contrast term {cfg['w_contrast']:g} and the fused lethal rule "
             f"({cfg['contrast_lethal']:g}, {cfg['fused_step_ratio']:g}); per frame, the cells within "
             f"{r['max_range_m']:g} m: 'frame' = the lethal share of its field cells (open-ground twin: of its "
             f"cells outside the fields), 'window' = the largest lethal share of a {r['window_m']} x "
             f"{r['window_m']} m window on such a cell (at least {r['min_observed']} observed 1 m cells; the "
             "floor's figure), 'step' = the 0.9 quantile of those cells' step "
             "ratio (step / lethal step at the range); quantiles q10 / q50 / q90 over the frames; AUC = P(a field "
             "frame's figure > an open-ground frame's).", "",
             "| site | set | rocks | field frames | frame share: field / open | window share: field / open | "
             "step ratio q90: field / open | AUC field vs open: frame, window, step |", "|---|---|---|---|---|---|---|---|"]
    for name, site in r["sites"].items():
        lines.append(f"| {name} | {site['set']} | {site['rocks']} | {site['n_field_poses']} | "
                     + " | ".join(f"{q(site[f'{k}_quantiles_field'])} ; {q(site[f'{k}_quantiles_open'])}"
                                  for k in ("frame", "window", "step_q90"))
                     + " | " + ", ".join(f(site.get(f"auc_{k}_field_vs_open"))
                                         for k in ("frame", "window", "step_q90")) + " |")
    for set_name, m in r.get("medium_vs_small", {}).items():
        lines += ["", f"_{set_name.capitalize()} sites, P(a medium-rock field frame's figure > a small-rock field "
                      f"frame's): frame share {f(m['frame'])}, window share {f(m['window'])}, "
                      f"step ratio q90 {f(m['step_q90'])} (0.5 = not told apart)._"]
    return "\n".join(lines)


@_section("docs/results/lethal_rule.json")
def lethal_rule(r) -> str:
    """The fused lethal rule: the profile's and the tune-set choice per site (scripts/bench_lethal_rule.py)."""
    profile, chosen = tuple(r["profile_rule"]), tuple(r["chosen_rule"])
    lines = [f"`docs/results/lethal_rule.json`: cells within 10 m of the rover, {r['poses_per_site']} field-edge poses "
             "per site and their open-ground twins. Rule = (contrast_lethal, fused_step_ratio); (0, -) is the "
             "geometric rule alone. Chosen on the tune sites: of the rules with precision >= "
             f"{r['targets']['precision']:g} and recall >= {r['targets']['recall']:g} on {r['tune_rock_site']}, the "
             "fewest false marks per field-edge frame over both tune sites.", "",
             "| site | set | rule | lethal precision / recall (rock cells) | false marks per frame: field edge / "
             "open ground |", "|---|---|---|---|---|"]
    for name, site in r["sites"].items():
        by_rule = {(s["contrast_lethal"], s["fused_step_ratio"]): s for s in site["rules"]}
        geometric = next(s for s in site["rules"] if s["contrast_lethal"] == 0)
        for label, s in (("geometric (0, -)", geometric), (f"profile {profile}", by_rule.get(profile)),
                         (f"chosen {chosen}", by_rule.get(chosen))):
            if s is None or (label.startswith("chosen") and chosen == profile):
                continue
            pr = (f"{s['precision']:.2f} / {s['recall']:.2f} ({s['n_rock_cells']})" if s["n_rock_cells"]
                  else f"- ({s['n_rock_cells']})")
            lines.append(f"| {name} | {site['set']} | {label} | {pr} | {s['false_marks_per_field_frame']:.2f} / "
                         f"{s['false_marks_per_open_frame']:.2f} |")
    items = []
    for name, site in r["sites"].items():
        s = {(s["contrast_lethal"], s["fused_step_ratio"]): s for s in site["rules"]}.get(chosen)
        if s is not None and s["n_rock_cells"]:
            items.append((f"{name} ({site['set']})", bool(s["precision"] >= r["targets"]["precision"]
                                                          and s["recall"] >= r["targets"]["recall"]),
                          f"{s['precision']:.2f} / {s['recall']:.2f}"))
    met, missed = _met_missed(items)
    lines += ["", f"_The chosen rule {chosen} against the lethal-rock target: met on {met}; missed on {missed}._"]
    grid = []
    for name, site in r["sites"].items():
        rules = site["rules"]
        if rules and rules[0]["n_rock_cells"]:
            ok = sum(bool(s["precision"] >= r["targets"]["precision"] and s["recall"] >= r["targets"]["recall"])
                     for s in rules)
            best = max((s["precision"] for s in rules if math.isfinite(s["precision"])), default=math.nan)
            grid.append(f"{name} {ok} of {len(rules)} (highest precision {best:.2f})")
    lines += ["", "_Rules of the grid that meet both lethal-rock targets: " + "; ".join(grid) + "._"]
    return "\n".join(lines) + "\n"


@_section("docs/results/perception.json")
def perception_targets(r) -> str:
    """Which see-at-range targets are met on which sites, from perception.json's unrounded figures."""
    sites = r["sites"]
    lines = ["| target | band / rule | met on (sites) | missed on |", "|---|---|---|---|"]
    bands = sorted({b for s in sites.values() for b in s["bands"]
                    if _band_upper_m(b) <= PERCEPTION_AUC_MAX_RANGE_M}, key=_band_upper_m)
    clear: dict[str, dict[str, int]] = {}
    channels = [("cost", "AUC local cost")] + [(f"cost_pool{k}", f"AUC local cost, contrast pooled {k} x {k}")
                                               for k in r.get("pooled_windows", [])]
    for channel, label in channels:
        counts = clear[label] = {"above": 0, "below": 0, "with interval": 0}
        for band in bands:
            have = {name: s for name, s in sites.items() if f"auc_{channel}" in s["bands"].get(band, {})}
            items = [(f"{name} ({s['set']})", s["bands"][band][f"auc_{channel}"] >= PERCEPTION_AUC_TARGET,
                      auc_with_interval(s["bands"][band], channel, 3)) for name, s in have.items()]
            for s in have.values():
                ci = s["bands"][band].get(f"auc_{channel}_ci95")
                if ci is not None:
                    counts["with interval"] += 1
                    counts["above"] += ci[0] >= PERCEPTION_AUC_TARGET
                    counts["below"] += ci[1] < PERCEPTION_AUC_TARGET
            met, missed = _met_missed(items)
            lines.append(f"| {label}, field vs open ground, >= {PERCEPTION_AUC_TARGET:.2f} | {band} m | {met} | {missed} |")
    rock_sites = {name: s for name, s in sites.items() if s.get("n_rock_cells_10m", 0) > 0}
    for rule, prefix in (("geometric", ""), ("contrast + step fusion", "fused_")):
        items = []
        for name, s in rock_sites.items():
            p, rc = s[f"{prefix}lethal_precision_10m"], s[f"{prefix}lethal_recall_10m"]
            ok = bool(math.isfinite(p) and math.isfinite(rc) and p >= LETHAL_PRECISION_TARGET
                      and rc >= LETHAL_RECALL_TARGET)
            items.append((name, ok, f"({p:.2f} / {rc:.2f})"))
        met, missed = _met_missed(items)
        lines.append(f"| lethal rock cells within 10 m: recall >= {LETHAL_RECALL_TARGET:.1f} at precision >= "
                     f"{LETHAL_PRECISION_TARGET:.1f} (precision / recall) | {rule} | {met} | {missed} |")
    lines.append("")
    for label, counts in clear.items():
        if counts["with interval"]:
            lines.append(f"_{label}: of the {counts['with interval']} site-bands, the AUC's 95 % pose-bootstrap "
                         f"interval lies wholly above {PERCEPTION_AUC_TARGET:.2f} on {counts['above']}, wholly below it "
                         f"on {counts['below']}, and includes it on "
                         f"{counts['with interval'] - counts['above'] - counts['below']}._")
            lines.append("")
    lines.append(f"_AUC compared unrounded (shown to three decimals): a site shown as 0.80 in the table above can miss it. "
                 f"The lethal-rock target applies to the sites with rock cells within 10 m "
                 f"({', '.join(rock_sites) or 'none'})._")
    return "\n".join(lines) + "\n"


@_section("docs/results/perception_fusion.json")
def perception_fusion(r) -> str:
    """Cost and contrast AUC of one frame's local costmap against fusing the frames of an approach
    (newest observation, mean), per site and band, with the mean's gain over a single frame."""
    lines = [f"`docs/results/perception_fusion.json`: {r['sequences_per_site']} approach sequences per site, "
             f"`max_count` {r['max_count']}.", "",
             "| site | set | band [m] | approaches | field / open cells (of mean) | AUC cost: single / newest / mean | "
             "AUC contrast: single / mean | cost AUC gain, mean - single [95 % CI] |", "|---|---|---|---|---|---|---|---|"]
    per_band: dict[str, list[tuple[bool, int]]] = {}
    for name, s in r["sites"].items():
        for band, b in s["bands"].items():
            single, newest, mean = b["single"], b["newest"], b["mean"]
            gain = b["mean_minus_single"]["cost"]
            lo, hi = gain["ci95"]
            lines.append(f"| {name} | {s['set']} | {band} | {s['n_sequences']} | {mean['n_field']} / {mean['n_open']} | "
                         f"{single['auc_cost']:.2f} / {newest['auc_cost']:.2f} / {mean['auc_cost']:.2f} | "
                         f"{single['auc_contrast']:.2f} / {mean['auc_contrast']:.2f} | "
                         f"{gain['value']:+.3f} [{lo:+.3f}, {hi:+.3f}] |")
            side = 1 if lo > 0 else (-1 if hi < 0 else 0)
            per_band.setdefault(band, []).append((mean["auc_cost"] >= PERCEPTION_AUC_TARGET, side))
    lines.append("")
    for band, items in per_band.items():
        n = len(items)
        above = sum(1 for _, side in items if side > 0)
        below = sum(1 for _, side in items if side < 0)
        lines.append(f"* {band} m: mean-fused cost AUC >= {PERCEPTION_AUC_TARGET:.2f} (unrounded) on "
                     f"{sum(ok for ok, _ in items)} of {n} sites; the gain's 95 % interval excludes 0 on "
                     f"{above + below} of {n} ({above} above 0, {below} below).")
    return "\n".join(lines) + "\n"


PERCEPTION_SPEC = "ros_ws/src/nerf_nav/config/experiments/perception.yaml"
FULL_SPEC = "ros_ws/src/nerf_nav/config/experiments/full.yaml"
PERCEPTION_HELDOUT_SPEC = "ros_ws/src/nerf_nav/config/experiments/perception_heldout.yaml"


def _seed_ranges(seeds) -> str:
    """[0, 1, 2, 5, 7, 8] -> "0-2, 5, 7-8"; none -> "-"."""
    seeds = sorted(set(seeds))
    if not seeds:
        return "-"
    parts, start, prev = [], seeds[0], seeds[0]
    for s in seeds[1:] + [None]:
        if s is not None and s == prev + 1:
            prev = s
            continue
        parts.append(str(start) if start == prev else f"{start}-{prev}")
        if s is not None:
            start = prev = s
    return ", ".join(parts)


def _map_seed_key(value):
    return None if value in (None, "") else int(value)


def _stop_places(specs: tuple[str, ...], site: str, map_seed: int, method: str, near_m: float = 10.0):
    """Where a rock stopped `method` on `site`'s map `map_seed`, per spec (docs/results/<spec>/runs): the
    stopped runs' last trajectory poses, their median, and how many lie within `near_m` of the median of
    every listed spec's stops."""
    import statistics

    def render_stop_places(root: Path) -> str:
        stops = {}
        for spec in specs:
            runs = [v for k, v in terminal_summaries(root / "docs" / "results" / spec / "runs").items()
                    if k[0] == site and k[1] == map_seed and k[3] == method]
            if runs:
                stops[spec] = (len(runs), [(float(r["trajectory"][-1][1]), float(r["trajectory"][-1][2])) for r in runs
                                           if r.get("outcome") == "stuck" and r.get("trajectory")])
        if not stops:
            return _missing(f"docs/results/{specs[0]}/runs")
        pooled = [p for _, ps in stops.values() for p in ps]
        centre = (statistics.median(p[0] for p in pooled), statistics.median(p[1] for p in pooled)) if pooled else None
        where = f"({centre[0]:.1f}, {centre[1]:.1f})" if centre else "n/a"
        lines = [f"Runs of `{method}` on {site} map {map_seed} that a rock stopped: where each stopped (the last pose "
                 f"of its `summary.json` trajectory). The median of all {len(pooled)} stops below is {where} [m].", "",
                 f"| runs of | terminal runs | stopped by a rock | median stop (x, y) [m] | stops within {near_m:g} m "
                 "of the median of all |", "|---|---|---|---|---|"]
        for spec, (n, ps) in stops.items():
            med = (f"({statistics.median(p[0] for p in ps):.1f}, {statistics.median(p[1] for p in ps):.1f})"
                   if ps else "-")
            near = sum(math.hypot(p[0] - centre[0], p[1] - centre[1]) <= near_m for p in ps) if ps else 0
            lines.append(f"| `{spec}` | {n} | {len(ps)} | {med} | {near} of {len(ps)} |")
        return "\n".join(lines)
    return render_stop_places


def terminal_summaries(runs_dir: Path) -> dict[tuple, dict]:
    """Terminal run summaries under runs_dir by (site, map seed, map hash, method, seed); none if it is
    absent. The map hash is part of the key (as in `experiment.stats.pair_key`), so a section that pairs
    the runs of two directories pairs only runs on the same map build.

    Several sections read the same directory on one `write_results.py` run (the perception spec's ~480
    summaries: its progress, its stalls, every pilot's outcomes), so the parse is cached on the summary
    files' names, sizes and modification times: a changed or added summary is read again."""
    files = tuple(sorted(runs_dir.glob("*/summary.json"))) if runs_dir.is_dir() else ()
    signature = tuple((str(f), st.st_size, st.st_mtime_ns) for f in files for st in [f.stat()])
    return dict(_parse_summaries(runs_dir, signature))


@functools.lru_cache(maxsize=16)
def _parse_summaries(runs_dir: Path, signature: tuple) -> tuple:
    from nerf_nav.experiment.aggregate import TERMINAL
    from nerf_nav.experiment.runner import read_summary

    out = {}
    for run_dir in sorted(Path(f).parent for f, _, _ in signature):
        s = read_summary(run_dir)
        if s is not None and s.get("outcome") in TERMINAL:
            try:
                key = (s.get("scenario"), _map_seed_key(s.get("map_seed")), s.get("map_hash") or "", s.get("method"),
                       int(s.get("seed", -1)))
            except (TypeError, ValueError):  # a summary without a usable seed or map seed: left out, named
                logging.getLogger(__name__).warning("%s: summary without an integer seed / map seed, left out",
                                                    run_dir)
                continue
            out[key] = s
    return tuple(out.items())


#: what must repeat exactly when a run is made again (same site, map build, method, seed, parameters)
REPEAT_FIELDS = ("outcome", "true_cost", "perceived_cost", "distance_m", "time_s", "replans", "frames", "collisions")


def run_repeats(root: Path, rel_a: str, rel_b: str) -> str:
    """Determinism across two specs: the units both ran (same site, map seed and build, method and
    seed) with the same parameter file hash, and how many repeat every REPEAT_FIELDS value exactly."""
    a = terminal_summaries(root / rel_a / "runs")
    b = terminal_summaries(root / rel_b / "runs")
    if not a or not b:
        return _missing(f"{rel_a}/runs or {rel_b}/runs")
    groups: dict[tuple[str, str], list] = {}
    for key in sorted(set(a) & set(b), key=str):
        sa, sb = a[key], b[key]
        if sa.get("params_sha256") != sb.get("params_sha256"):
            continue
        differing = [f for f in REPEAT_FIELDS if sa.get(f) != sb.get(f)]
        groups.setdefault((key[0], key[3]), []).append((key, differing))
    lines = [f"Units run by both `{rel_a}` and `{rel_b}` on the same map build with the same parameter file "
             f"(its sha256), and how many repeat exactly ({', '.join(REPEAT_FIELDS)}).", "",
             "| site | method | units | identical | differing (first 3: map seed, seed: fields) |", "|---|---|---|---|---|"]
    for (site, method), items in groups.items():
        bad = [(k, d) for k, d in items if d]
        shown = "; ".join(f"m{k[1]} s{k[4]}: {', '.join(d)}" for k, d in bad[:3]) or "-"
        lines.append(f"| {site} | {method} | {len(items)} | {len(items) - len(bad)} | {shown} |")
    if not groups:
        lines.append("| - | - | 0 | - | - |")
    return "\n".join(lines) + "\n"


def heldout_rule_one(c, alpha: float = 0.05) -> dict:
    """The held-out spec's rule 1 on a pooled `stats.Comparison` of krr_nerf against krr_position
    (docs/planning.md): confirmed if McNemar p < alpha with krr_nerf ahead, or the true-cost interval
    wholly below 0, and neither measure significantly favours krr_position. Read with the true cost
    over the units both reached (the rule as amended) and over all units (its first wording)."""
    from nerf_nav.experiment.stats import excludes_zero

    reach_for = c.reached_p < alpha and c.reached_method > c.reached_baseline
    reach_against = c.reached_p < alpha and c.reached_method < c.reached_baseline
    out = {}
    for wording, cost in (("amended", c.true_cost_reached), ("first", c.true_cost)):
        cost_for = excludes_zero(cost) and cost["high"] < 0
        cost_against = excludes_zero(cost) and cost["low"] > 0
        out[wording] = {"confirmed": bool((reach_for or cost_for) and not (reach_against or cost_against)),
                        "reach_for": reach_for, "reach_against": reach_against,
                        "cost_for": cost_for, "cost_against": cost_against, "cost": cost}
    return out


def perception_heldout_verdict(root: Path, spec_rel: str = PERCEPTION_HELDOUT_SPEC,
                               full_rel: str = "docs/results/experiment_full/runs.csv") -> str:
    """The held-out spec's committed rule applied to its runs.csv once every planned run is in
    (rule 3): rule 1 (NeRF against position, pooled), then rule 2 (the profile against the shipped
    defaults, the full spec's runs of the same units) where rule 1 holds."""
    from nerf_nav.experiment import stats
    from nerf_nav.experiment.aggregate import _diff, read_csv, terminal
    from nerf_nav.experiment.compare import across_specs
    from nerf_nav.experiment.spec import load_spec

    def _interval_text(d: dict) -> str:  # the tables' own format, with the pair count
        return _diff(d, 2, count=True)

    spec = load_spec(root / spec_rel)
    rel = _spec_out_rel(spec) / "runs.csv"
    if not (root / rel).is_file():
        return _missing(str(rel))
    rows = terminal(read_csv(root / rel))
    planned_jobs = {(j.site, j.map_seed, j.method, j.seed) for j in spec.runs()}
    planned = len(planned_jobs)
    rows = [r for r in rows if (r["scenario"], _map_seed_key(r.get("map_seed")), r["method"], int(r["seed"]))
            in planned_jobs]
    if len(rows) < planned:
        return f"No verdict yet (rule 3): {len(rows)} of {planned} planned runs in `{rel}`.\n"
    c = stats.compare(rows, "krr_nerf", "krr_position", group="all report sites")
    r1 = heldout_rule_one(c)
    lines = [f"All {planned} planned runs are in (`{rel}`). Rule 1, pooled over {c.n_pairs} units, `krr_nerf` "
             f"against `krr_position`: reached {c.reached_method} / {c.reached_baseline}, McNemar p {c.reached_p:.3g}; "
             f"true-cost difference over the units both reached {_interval_text(c.true_cost_reached)}, over all "
             f"units {_interval_text(c.true_cost)}.", "",
             "| reading of rule 1 | krr_nerf ahead in reached | krr_position ahead in reached | true cost below 0 | "
             "true cost above 0 | verdict |", "|---|---|---|---|---|---|"]
    for wording, label in (("amended", "as amended (true cost over the units both reached)"),
                           ("first", "first wording (true cost over all units)")):
        v = r1[wording]
        yes = lambda b: "yes" if b else "no"  # noqa: E731
        lines.append(f"| {label} | {yes(v['reach_for'])} | {yes(v['reach_against'])} | {yes(v['cost_for'])} | "
                     f"{yes(v['cost_against'])} | {'**confirmed**' if v['confirmed'] else '**not confirmed**'} |")
    lines.append("")
    if not r1["amended"]["confirmed"]:
        lines.append("Rule 2 is not reached (it needs rule 1 confirmed): the profile stays an experiment profile, "
                     "not the shipped default.")
    elif not (root / full_rel).is_file():
        lines.append(f"Rule 2 needs `{full_rel}`, which is missing.")
    else:
        pooled = [d for d in across_specs(read_csv(root / full_rel), read_csv(root / rel), "(perception)")
                  if d["group"] == "all these sites" and d["method"] == "krr_nerf (perception)"]
        d = pooled[0]
        loss = (d["reached_p"] < 0.05 and d["reached_method"] < d["reached_baseline"]) or \
            (math.isfinite(d["true_cost"]["low"]) and d["true_cost"]["low"] > 0)
        ok = d["reached_method"] >= d["reached_baseline"] and not loss
        lines.append(f"Rule 2, `krr_nerf` with the profile against the shipped defaults over {d['n_pairs']} units: "
                     f"reached {d['reached_method']} / {d['reached_baseline']}, McNemar p {d['reached_p']:.3g}, "
                     f"true-cost difference {_interval_text(d['true_cost'])}: "
                     + ("**holds**: the profile becomes the shipped default." if ok else
                        "**does not hold**: the profile stays an experiment profile."))
    return "\n".join(lines) + "\n"


def _spec_out_rel(spec) -> Path:
    """A spec's results directory, relative to the repository where it lies inside it."""
    from nerf_nav.paths import REPO_ROOT

    out = Path(spec.out)
    return out.relative_to(REPO_ROOT) if out.is_relative_to(REPO_ROOT) else out


def _map_build_label(summary: dict) -> str:
    """'<map hash> (<CPU that built it>)' of a run summary; the CPU is the build's `cpu` before its
    parenthesis (cores and threads), 'CPU n/a' where the summary does not record it."""
    cpu = str((summary.get("map_build") or {}).get("cpu") or "CPU n/a").split(" (")[0]
    return f"{summary.get('map_hash') or 'hash n/a'} ({cpu})"


def experiment_progress(root: Path, spec_rel: str = PERCEPTION_SPEC) -> str:
    """How far a spec spread over sessions has run (default the perception spec): per site and map,
    per method the run seeds whose run directory holds a terminal summary, against the spec's plan
    (read from the spec; no map is loaded or hashed: a run is identified by its summary's scenario,
    map seed, method and seed)."""
    from nerf_nav.experiment.aggregate import TERMINAL, read_csv
    from nerf_nav.experiment.spec import load_spec
    from nerf_nav.experiment.sweep import projected_core_hours, task_seconds_by_site

    if not (root / spec_rel).is_file():
        return _missing(spec_rel)
    spec = load_spec(root / spec_rel)
    out_rel = _spec_out_rel(spec)
    out_dir = root / out_rel
    planned = {(j.site, j.map_seed, j.method, j.seed) for j in spec.runs()}
    summaries = {(site, k, method, seed): s for (site, k, _, method, seed), s
                 in terminal_summaries(out_dir / "runs").items() if (site, k, method, seed) in planned}
    done = set(summaries)
    methods = list(spec.methods)
    lines = [f"Spec `{spec_rel}`: run seeds with a terminal summary in `{out_rel}/runs/*/summary.json`, "
             f"per site, map and method (planned: seeds {_seed_ranges(spec.seeds)} for every method), and "
             "the map builds those runs drove on (hash, and the CPU that built it).", "",
             "| site | set | map | " + " | ".join(methods) + " | runs done / planned | run tasks [core-h] | map builds |",
             "|---|---|---|" + "---|" * len(methods) + "---|---|---|"]
    for site in spec.sites:
        for k in site.map_seeds:
            cells = [_seed_ranges(seed for (st, m, meth, seed) in done if st == site.name and m == k and meth == method)
                     for method in methods]
            n_done = sum(1 for key in done if key[0] == site.name and key[1] == k)
            n_plan = sum(1 for key in planned if key[0] == site.name and key[1] == k)
            builds = sorted({_map_build_label(s) for key, s in summaries.items() if key[:2] == (site.name, k)})
            task_h = _task_hours(s for key, s in summaries.items() if key[:2] == (site.name, k))
            lines.append(f"| {site.name} | {site.set} | {'-' if k is None else k} | " + " | ".join(cells)
                         + f" | {n_done} / {n_plan} | {task_h[0]:.2f} | {', '.join(builds) or '-'} |")
    csv_note = ""
    if (out_dir / "runs.csv").is_file():
        rows = read_csv(out_dir / "runs.csv")
        n_csv = sum(1 for row in rows if row.get("outcome") in TERMINAL)
        csv_note = f"; `{out_rel}/runs.csv` (the tables below, written by `--collect`) holds {n_csv} terminal runs"
    lines += ["", f"In all {len(done)} of {len(planned)} planned runs are done{csv_note}."]
    hours, timed = _task_hours(summaries.values())
    if timed and len(done) < len(planned):
        need = projected_core_hours([key[0] for key in planned - done], task_seconds_by_site(summaries.values()),
                                    hours * 3600.0 / timed)
        lines[-1] += (f" Their run tasks took {hours:.2f} core-hours ({timed} with a task time), so the other "
                      f"{len(planned) - len(done)} runs need about {need:.1f} more at each site's own rate so far "
                      "(the overall rate at a site without one), plus their map builds.")
    return "\n".join(lines) + "\n"


def _task_hours(summaries) -> tuple[float, int]:
    """(core-hours of the runs' `task_wall_s`, one single-threaded slot each; how many runs record one)."""
    walls = [float(s["task_wall_s"]) for s in summaries if s.get("task_wall_s") is not None]
    return sum(walls) / 3600.0, len(walls)


#: a stall: the rover stayed within STALL_RADIUS_M of a mark for at least STALL_MIN_S of sim time (the
#: no-progress check of config/experiments/perception_blocked_params.yaml)
STALL_RADIUS_M = 5.0
STALL_MIN_S = 40.0


def perception_stalls(root: Path, spec_rel: str = PERCEPTION_SPEC) -> str:
    """Per site and method of the perception spec: the longest spell each run's rover stayed within
    STALL_RADIUS_M of one point (`eval/stalls.py`, on its committed trajectory), reached against timed out."""
    import statistics

    from nerf_nav.eval.stalls import longest_stall_s
    from nerf_nav.experiment.spec import load_spec

    if not (root / spec_rel).is_file():
        return _missing(spec_rel)
    spec = load_spec(root / spec_rel)
    runs_rel = _spec_out_rel(spec) / "runs"
    if not (root / runs_rel).is_dir():
        return _missing(str(runs_rel))
    by: dict[tuple[str, str], list[tuple[str, float]]] = {}
    for (site, _, _, method, _), s in terminal_summaries(root / runs_rel).items():
        by.setdefault((site, method), []).append(
            (s["outcome"], longest_stall_s(s.get("trajectory") or [], STALL_RADIUS_M)))

    def med(values) -> str:
        return f"{statistics.median(values):.0f}" if values else "-"

    order = {site.name: i for i, site in enumerate(spec.sites)}
    lines = [f"Terminal runs of `{spec_rel}`, from each run's `trajectory` in `{runs_rel}/*/summary.json`: "
             f"the longest spell of sim time the rover stayed within {STALL_RADIUS_M:g} m of one point "
             "(stuck: a rock stopped it; rejected: the planner declared the goal unreachable).", "",
             "| site | method | runs | reached / timed out / stuck / rejected | longest spell, median: reached / "
             f"timed out / stuck [s] | runs with a spell >= {STALL_MIN_S:g} s: reached / timed out / stuck |",
             "|---|---|---|---|---|---|"]
    for (site, method), runs in sorted(by.items(), key=lambda kv: (order.get(kv[0][0], 99), kv[0][1])):
        spells = {o: [st for oc, st in runs if oc == o] for o in ("reached", "timeout", "stuck")}
        rejected = len(runs) - sum(len(v) for v in spells.values())
        lines.append(f"| {site} | {method} | {len(runs)} | "
                     + " / ".join(str(len(v)) for v in spells.values()) + f" / {rejected} | "
                     + " / ".join(med(v) for v in spells.values()) + " | "
                     + " / ".join(str(sum(st >= STALL_MIN_S for st in v)) for v in spells.values()) + " |")
    return "\n".join(lines) + "\n"


#: the no-progress check of the blocked pilots, the values of the stall table
BLOCKED_PILOT_CHECK = {"radius_m": STALL_RADIUS_M, "timeout_s": STALL_MIN_S}


def _blocked_outcomes(pilot_dir: str, base_dir: str = "experiment_perception"):
    """The section of a no-progress pilot (docs/results/<pilot_dir>) against the runs of docs/results/<base_dir>
    (default the perception spec's) on the same units, on the same map build (hash): how often the check fired
    (replayed on each committed trajectory, `eval/stalls.checks_fired`) and how the outcome moved."""
    def render_outcomes(root: Path) -> str:
        from nerf_nav.eval.stalls import checks_fired

        base_rel, pilot_rel = f"docs/results/{base_dir}/runs", f"docs/results/{pilot_dir}/runs"
        pilot = terminal_summaries(root / pilot_rel)
        if not pilot:
            return _missing(pilot_rel)
        base = terminal_summaries(root / base_rel)
        lines = [f"Terminal runs of `{pilot_rel}` paired with `{base_rel}` (same site, map, method and seed); the "
                 f"check ({BLOCKED_PILOT_CHECK['radius_m']:g} m in {BLOCKED_PILOT_CHECK['timeout_s']:g} s) replayed on "
                 "each run's committed trajectory.", "",
                 "| method | pairs | pilot runs in which the check fired | perception runs in which it would have "
                 "fired | reached in both | rescued (pilot only) | lost (perception only) | in neither |",
                 "|---|---|---|---|---|---|---|---|"]
        for method in sorted({k[3] for k in pilot}):
            keys = sorted(k for k in pilot if k[3] == method and k in base)  # the key holds the map hash
            fired = sum(checks_fired(pilot[k].get("trajectory") or [], **BLOCKED_PILOT_CHECK) > 0 for k in keys)
            would = sum(checks_fired(base[k].get("trajectory") or [], **BLOCKED_PILOT_CHECK) > 0 for k in keys)
            moves = [(bool(base[k]["reached"]), bool(pilot[k]["reached"])) for k in keys]
            lines.append(f"| {method} | {len(keys)} | {fired} | {would} | {moves.count((True, True))} | "
                         f"{moves.count((False, True))} | {moves.count((True, False))} | {moves.count((False, False))} |")
        return "\n".join(lines) + "\n"
    render_outcomes.__name__ = f"{pilot_dir}_outcomes"
    return render_outcomes


def _cpu_processes() -> tuple[str, ...]:
    """The processes of a run as the launcher names them (launch: the launcher with its monitor)."""
    from nerf_nav.launch.graph import MODULES

    return (*MODULES, "launch")


def _cpu_values(summary: dict) -> dict[str, float]:
    """A summary's node_cpu_s, keeping only finite, non-negative numbers (bad entries are left out)."""
    raw = summary.get("node_cpu_s")
    if not isinstance(raw, dict):
        return {}
    return {str(k): float(v) for k, v in raw.items()
            if isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v) and v >= 0}


def run_cpu(root: Path, rel: str) -> str:
    """Where a run's CPU goes: per site and method, the median CPU seconds of each process over the
    terminal runs under `rel` that record them (summary.json's node_cpu_s, read by the launcher just
    before it stops the nodes), its share of the median run's total, and the median mission wall time.
    A process some runs lack (no recorder, a node that died) has its count beside its median."""
    import numpy as np

    runs = [(s, cpu) for s in terminal_summaries(root / rel).values() for cpu in [_cpu_values(s)] if cpu]
    if not runs:
        return f"_(no run under `{rel}` records its CPU seconds per process yet)_\n"
    order = _cpu_processes()
    seen = {n for _, cpu in runs for n in cpu}
    names = [n for n in order if n in seen] + sorted(seen - set(order))
    lines = ["| site | method | runs | " + " | ".join(f"{n} [s]" for n in names)
             + " | total CPU [s] | mission wall [s] |", "|---|---|---|" + "---|" * (len(names) + 2)]
    groups: dict[tuple[str, str], list] = {}
    for s, cpu in runs:
        groups.setdefault((str(s.get("scenario")), str(s.get("method"))), []).append((s, cpu))
    for (site, method), rs in sorted(groups.items()):
        total = float(np.median([sum(cpu.values()) for _, cpu in rs]))
        cells = []
        for n in names:
            vals = [cpu[n] for _, cpu in rs if n in cpu]
            if not vals:
                cells.append("-")
                continue
            med = float(np.median(vals))
            share = f" ({100.0 * med / total:.0f} %)" if total > 0 else ""
            count = f", n {len(vals)}" if len(vals) < len(rs) else ""
            cells.append(f"{med:.1f}{share}{count}")
        wall = [float(s["wall_s"]) for s, _ in rs
                if isinstance(s.get("wall_s"), (int, float)) and math.isfinite(s["wall_s"])]
        lines.append(f"| {site} | {method} | {len(rs)} | " + " | ".join(cells) + f" | {total:.1f} | "
                     + (f"{float(np.median(wall)):.1f}" if wall else "n/a") + " |")
    lines += ["", f"_Medians over the terminal runs under `{rel}` that record `node_cpu_s`; in brackets each "
              "process's median as a share of the median run's total. CPU seconds are user + system time of "
              "every thread, from the process's start to the mission's end (start-up included, shutdown not; a "
              "node that died is missing, a respawned one counts its last process only); mission wall = `wall_s`, "
              "from the goal to the end, so CPU over wall overstates the load during the mission._"]
    return "\n".join(lines) + "\n"


#: results directories whose sweeps wrote a timing.json (the throughput section lists those present)
TIMING_DIRS = ("experiment_quick", "experiment", "experiment_perception", "experiment_pilot", "experiment_pilot_medium",
               "experiment_full", "experiment_perception_heldout")


def throughput(root: Path) -> str:
    """Runs per core-hour as each sweep measured it (`scripts/run_experiment.py` writes timing.json)."""
    lines = ["| results | spec | runs done | slots | mean run task [s] | runs per core-hour (tasks) | "
             "runs per core-hour (sweep wall, map builds included) | map builds [s] | machine | load avg 1 min |",
             "|---|---|---|---|---|---|---|---|---|---|"]
    found = 0
    notes: list[str] = []
    for name in TIMING_DIRS:
        t = _json(root, f"docs/results/{name}/timing.json")
        if t is None:
            continue
        found += 1
        pieces = t.get("pieces") or [t]
        for i, piece in enumerate(pieces, 1):
            load = piece.get("load_avg_1min")
            load_txt = " -> ".join(f"{v:.1f}" for v in load) if load else "n/a"
            label = f"`docs/results/{name}/`"
            if len(pieces) > 1:
                label += f", piece {i} of {len(pieces)} ({piece.get('scope') or 'scope n/a'})"
            lines.append(f"| {label} | {t.get('spec', 'n/a')} | {piece['runs_done']} | {piece['slots']} | "
                         f"{piece.get('run_task_s_mean') or 'n/a'} | {piece.get('runs_per_core_hour') or 'n/a'} | "
                         f"{piece.get('sweep_runs_per_core_hour') or 'n/a'} | {piece.get('maps_s') or 0:.0f} | "
                         f"{piece.get('machine') or 'n/a'} | {load_txt} |")
        if len(pieces) > 1:
            notes.append(f"`docs/results/{name}/` ran in {len(pieces)} pieces: {t['pieces_runs_done']} runs in "
                         f"{t['pieces_sweep_s'] / 3600.0:.2f} h of sweep wall time in all.")
    if not found:
        return _missing("docs/results/experiment*/timing.json")
    return "\n".join(lines) + "\n" + "".join(f"\n_{n}_\n" for n in notes)


BENCH_PLANNING = "docs/results/bench_planning.json"


def _bench_planning(name: str):
    """One table of `scripts/bench_planning.py --out` (its heading dropped), with the command,
    machine and load it ran under."""
    def render_bench(root: Path) -> str:
        data = _json(root, BENCH_PLANNING)
        if data is None:
            return _missing(BENCH_PLANNING)
        table = data["tables"].get(name)
        if table is None:
            return f"_(`{BENCH_PLANNING}` has no `{name}` table: run `python scripts/bench_planning.py --sim --out {BENCH_PLANNING}`)_\n"
        body = "\n".join(line for line in table.splitlines() if not line.startswith("## ")).strip()
        load = data.get("load_avg_1min") or [math.nan, math.nan]
        return (f"{body}\n\n_`{data['command']}`: {data['machine']}, one thread, best of {data['repeat']}; "
                f"load average {load[0]:.1f} -> {load[1]:.1f}._\n")
    return render_bench


def bench_planning_summary(root: Path) -> str:
    """The planning cores against their targets, from `scripts/bench_planning.py --out`'s figures."""
    data = _json(root, BENCH_PLANNING)
    if data is None:
        return _missing(BENCH_PLANNING)
    f = data.get("figures", {})

    def astar(key: str) -> str:
        a = f.get(key)
        if not a:
            return "n/a"
        ratio = f", {a['heapq_ratio']:.0f}x faster than plain heapq A*" if a.get("heapq_ratio") else ""
        return f"{a['ms']:.0f} ms{ratio}"

    def num(key: str, fmt: str) -> str:
        return f"{format(f[key], fmt)} ms" if key in f else "n/a"

    worst = f.get("astar_1000x1000_worst_4")
    load = data.get("load_avg_1min") or [math.nan, math.nan]
    lines = ["| benchmark (`scripts/bench_planning.py`, one core) | measured | target |", "|---|---|---|",
             f"| stereo costmap, 320x240 frame (SGBM + grid) | {num('stereo_total_ms', '.0f')} | <= 50 ms |",
             f"| KRR update, 2000 samples, 50k-cell cluster | {num('krr_update_ms', '.1f')} | <= 30 ms |",
             f"| A* 550x270 (the paper's geometry, 4-connected) | {astar('astar_550x270_paper_4')} | <= 20 ms |",
             f"| A* 1000x1000 (the paper's geometry, 4-connected) | {astar('astar_1000x1000_paper_4')}"
             + (f" (worst case, random costs corner to corner: {worst['ms']:.0f} ms)" if worst else "") + " | <= 150 ms |",
             "", f"_`{data['command']}`: {data['machine']}, one thread, best of {data['repeat']}; "
                 f"load average {load[0]:.1f} -> {load[1]:.1f}._"]
    return "\n".join(lines) + "\n"


def _table(rel: str):
    def render_table(root: Path) -> str:
        p = root / rel
        return p.read_text() if p.is_file() else _missing(rel)
    return render_table


SECTIONS = {"bench_sim": bench_sim, "bench_mission": bench_mission, "field_pricing": field_pricing, "field_pricing_small": field_pricing_small, "field_pricing_price9": field_pricing_price9, "stop_views": stop_views, "exit_failures": exit_failures, "perception": perception, "lethal_rule": lethal_rule, "field_marks": field_marks, "rock_model": rock_model, "hazard_features": hazard_features, "hazard_bands": hazard_bands, "hazard_bands_capture": hazard_bands_capture, "hazard_bands_detail": hazard_bands_detail, "surface_points": surface_points,
            "route_breakdown": route_breakdown, "nerf": nerf,
            "clusters": clusters, "fresh_clone": fresh_clone, "throughput": throughput, "experiment_targets": experiment_targets,
            "experiment": _table("docs/results/experiment/table.md"),
            "experiment_perception": _table("docs/results/experiment_perception/table.md"),
            "perception_tuning": _table("docs/results/perception_tuning/table.md"),
            "perception_targets": perception_targets, "perception_fusion": perception_fusion,
            "perception_open_cost": perception_open_cost,
            "experiment_perception_progress": experiment_progress,
            "experiment_full_progress": functools.partial(experiment_progress, spec_rel=FULL_SPEC),
            "experiment_full": _table("docs/results/experiment_full/table.md"),
            "experiment_full_targets": _targets("docs/results/experiment_full/runs.csv"),
            "experiment_full_cpu": functools.partial(run_cpu, rel="docs/results/experiment_full/runs"),
            "experiment_perception_heldout_progress": functools.partial(experiment_progress,
                                                                        spec_rel=PERCEPTION_HELDOUT_SPEC),
            "perception_heldout_stalls": functools.partial(perception_stalls, spec_rel=PERCEPTION_HELDOUT_SPEC),
            "perception_heldout_verdict": perception_heldout_verdict,
            "perception_heldout_repeats": functools.partial(run_repeats, rel_a="docs/results/experiment_perception",
                                                            rel_b="docs/results/experiment_perception_heldout"),
            "experiment_perception_heldout": _table_against(
                "docs/results/experiment_perception_heldout/runs.csv", ("krr_position",)),
            "hazard_isotonic_pilot": _table_against("docs/results/experiment_hazard_isotonic_pilot/runs.csv",
                                                    ("krr_position", "krr_nerf")),
            "hazard_isotonic_pilot_vs_none": _against_base("experiment_full", "experiment_hazard_isotonic_pilot",
                                                           "(profile)"),
            "hazard_extend_pilot": _table("docs/results/experiment_hazard_extend_pilot/table.md"),
            "field_price_map0": _table("docs/results/experiment_field_price_map0/table.md"),
            "lethal_memory_heldout_outcomes": _outcome_pairs("experiment_perception_heldout",
                                                             "experiment_lethal_memory_heldout", "(lethal memory)"),
            **{name: section for spec, base in DETAIL_PATCH_SPECS.items()
               for name, section in _detail_patch_sections(spec, base).items()},
            **{f"detail_patch_{site}_three_maps{suffix}": section
               for site, (base, specs) in DETAIL_PATCH_SITES.items()
               for suffix, section in _three_map_sections(base, specs).items()},
            "lethal_memory_pilot_outcomes": _outcome_pairs("experiment_perception", "experiment_lethal_memory_pilot",
                                                           "(lethal memory)"),
            "field_price_map0_stops": _stop_places(("experiment_perception_heldout", "experiment_nerf_risk_heldout",
                                                    "experiment_field_evidence_map0", "experiment_field_price_map0",
                                                    "experiment_field_price_window_map0"),
                                                   "generated_102_medium", 0, "krr_nerf"),
            "field_price_window_map0": _table("docs/results/experiment_field_price_window_map0/table.md"),
            "cluster_support_map0": _table("docs/results/experiment_cluster_support_map0/table.md"),
            **{f"hazard_extend_pilot_vs_{base}": _against_base("experiment_hazard_isotonic_pilot",
                                                               "experiment_hazard_extend_pilot", "(extend)", base)
               for base in ("krr_nerf", "krr_position", "krr_nerf_hazard")},
            "hazard_extend_pilot_vs_none": _against_base("experiment_full", "experiment_hazard_extend_pilot",
                                                         "(extend)"),
            "hazard_isotonic_medium_pilot": _table_against(
                "docs/results/experiment_hazard_isotonic_medium_pilot/runs.csv", ("krr_position", "krr_nerf")),
            **{f"hazard_isotonic_medium_heldout_vs_{base}": _against_base(
                "experiment_rock_model_medium_base", "experiment_hazard_isotonic_medium_heldout", "(isotonic)", base)
               for base in ("krr_nerf", "krr_position")},
            "perception_stalls": perception_stalls, "blocked_pilot_outcomes": _blocked_outcomes("experiment_blocked_pilot"),
            "blocked_wide_pilot_outcomes": _blocked_outcomes("experiment_blocked_wide_pilot"),
            "stall_pilot_outcomes": _blocked_outcomes("experiment_stall_pilot"),
            "lethal_rule_pilot_outcomes": _blocked_outcomes("experiment_lethal_rule_pilot"),
            "field_evidence_pilot_outcomes": _blocked_outcomes("experiment_field_evidence_pilot"),
            "field_evidence_heldout_outcomes": _blocked_outcomes("experiment_field_evidence_heldout"),
            "rock_model_pilot_outcomes": _blocked_outcomes("experiment_rock_model_pilot"),
            "slow_arc_pilot": _table_against("docs/results/experiment_slow_arc_pilot/runs.csv", ("krr_position",)),
            "slow_arc_heldout": _table_against("docs/results/experiment_slow_arc_heldout/runs.csv", ("krr_position",)),
            "slow_arc_medium_heldout": _table_against("docs/results/experiment_slow_arc_medium_heldout/runs.csv",
                                                      ("krr_position",)),
            "slow_arc_medium_heldout_outcomes": _blocked_outcomes("experiment_slow_arc_medium_heldout",
                                                                  "experiment_perception_heldout"),
            "slow_arc_pilot_outcomes": _blocked_outcomes("experiment_slow_arc_pilot"),
            "slow_arc_heldout_outcomes": _blocked_outcomes("experiment_slow_arc_heldout",
                                                           "experiment_perception_heldout"),
            "nerf_risk_pilot_outcomes": _blocked_outcomes("experiment_nerf_risk_pilot"),
            "nerf_risk_heldout_outcomes": _blocked_outcomes("experiment_nerf_risk_heldout",
                                                            "experiment_perception_heldout"),
            "field_price_map0_vs_position": _against_base("experiment_perception_heldout",
                                                          "experiment_field_price_map0", "(NeRF risk at 9)",
                                                          "krr_position"),
            "nerf_risk_heldout_vs_position": _against_base("experiment_perception_heldout",
                                                           "experiment_nerf_risk_heldout", "(NeRF risk)", "krr_position"),
            **{f"nerf_risk_pilot_vs_{tag}_position": _against_base(base, "experiment_nerf_risk_pilot", "(NeRF risk)",
                                                                   "krr_position")
               for tag, base in (("perception", "experiment_perception"),
                                 ("field_evidence", "experiment_field_evidence_pilot"))},
            **{f"nerf_position_{spec}_vs_{base}": _against_base(a, f"experiment_nerf_position_{spec}", "(pilot)"
                                                               if spec == "pilot" else "(held out)", base)
               for spec, a in (("pilot", "experiment_perception"), ("heldout", "experiment_perception_heldout"))
               for base in ("krr_nerf", "krr_position")},
            "rock_model_heldout_outcomes": _blocked_outcomes("experiment_rock_model_heldout"),
            "rock_model_medium_outcomes": _blocked_outcomes("experiment_rock_model_medium",
                                                            "experiment_rock_model_medium_base"),
            "experiment_perception_targets": _targets("docs/results/experiment_perception/runs.csv"),
            "experiment_pilot": _table("docs/results/experiment_pilot/table.md"),
            "experiment_pilot_medium": _table("docs/results/experiment_pilot_medium/table.md"),
            "bench_planning_summary": bench_planning_summary,
            **{f"bench_planning_{name}": _bench_planning(name)
               for name in ("stereo", "krr", "astar", "clusters", "sim_accuracy", "sim_clusters")},
            **{name: _across_section(name, *spec) for name, spec in ACROSS_SECTIONS.items()}}


def render(name: str, root: Path) -> str:
    if name not in SECTIONS:
        raise KeyError(f"unknown generated section {name!r}; known: {sorted(SECTIONS)}")
    body = SECTIONS[name](root)
    return body if body.endswith("\n") else body + "\n"


def update_text(text: str, root: Path) -> str:
    """`text` with every generated section's body re-rendered."""
    return MARK.sub(lambda m: m.group(1) + render(m.group("name"), root) + m.group(4), text)


def targets(root: Path) -> list[Path]:
    """The markdown files that hold generated sections: README.md and docs/*.md."""
    files = [root / "README.md", *sorted((root / "docs").glob("*.md"))]
    return [f for f in files if f.is_file() and MARK.search(f.read_text())]
