"""Field separation of the local costmap at equal range (the sensor-model measurement).

Protocol: for every edge of every rock field, the rover stands outside the field at
range r (5-14 m) from the edge's midpoint, facing the field across the edge. The
"outside" set uses the same poses shifted along the edge's direction onto open
ground (no field cell within 20 m ahead), so both sets are seen at the same ranges,
incidence and sun azimuth. Per range band the AUC of a local-costmap channel (field
cells of the field poses vs all known cells of the open-ground poses) says how well
that channel tells a rock field from regolith; 0.5 is chance. Lethal precision and
recall of the medium rocks compare lethal cells with the true rock mask within 10 m.
"""
from __future__ import annotations

import dataclasses
import math
from collections.abc import Iterable

import numpy as np
from scipy.stats import mannwhitneyu

from nerf_nav.planning.cell_fusion import CellFusion
from nerf_nav.planning.global_costmap import window_lethal_share
from nerf_nav.planning.grid import Grid2D
from nerf_nav.planning.stereo_costmap import StereoCostmap, StereoCostmapConfig, grid_to_map
from nerf_nav.sim.scenario import Scenario
from nerf_nav.sim.simulation import Simulation
from nerf_nav.sim.world import World

BANDS_M = ((4.0, 7.0), (7.0, 10.0), (10.0, 15.0))
RANGES_M = (5.0, 8.0, 11.0, 14.0)
APPROACH_RANGES_M = (14.0, 11.0, 8.0, 5.0)  # 3 m a frame: 1.5 m/s at the 2 s sensor period
SHIFTS_M = (90.0, -90.0, 140.0, -140.0, 60.0, -60.0)


def auc(pos: np.ndarray, neg: np.ndarray) -> float:
    """P(score of a positive > score of a negative) (Mann-Whitney U / (n_pos n_neg)); NaN if a set is empty."""
    pos, neg = np.asarray(pos, float), np.asarray(neg, float)
    pos, neg = pos[np.isfinite(pos)], neg[np.isfinite(neg)]
    if pos.size == 0 or neg.size == 0:
        return float("nan")
    return float(mannwhitneyu(pos, neg, alternative="two-sided").statistic / (pos.size * neg.size))


def _edge_normals(scenario: Scenario, edge_step_m: float):
    """(midpoint, outward normal, edge direction) of every edge_step_m piece of every rock-field edge."""
    for fld in scenario.rock_fields:
        pts = np.asarray(fld.outline(), float)
        area2 = np.sum(pts[:, 0] * np.roll(pts[:, 1], -1) - np.roll(pts[:, 0], -1) * pts[:, 1])
        for a, b in zip(pts, np.roll(pts, -1, axis=0)):
            e = b - a
            length = float(np.hypot(*e))
            if length < 1e-6:
                continue
            t = e / length
            n_out = np.array([t[1], -t[0]]) if area2 > 0 else np.array([-t[1], t[0]])  # outward normal
            for k in range(max(1, int(length // edge_step_m))):
                yield a + t * (length * (k + 0.5) / max(1, int(length // edge_step_m))), n_out, t


def edge_poses(scenario: Scenario, world: World, ranges_m: Iterable[float] = RANGES_M,
               edge_step_m: float = 25.0, shifts_m: Iterable[float] = SHIFTS_M):
    """(field_poses, open_poses): lists of (x, y, yaw) facing a field edge, and their open-ground twins."""
    gt = world.ground_truth(1.0)
    reg = scenario.region
    field, open_ = [], []
    for mid, n_out, t in _edge_normals(scenario, edge_step_m):
        for r in ranges_m:
            p = mid + r * n_out
            yaw = math.atan2(-n_out[1], -n_out[0])
            if not _clear(gt, p, yaw, 0.0, r - 1.0) or not _inside(reg, p, 20.0):
                continue  # the rover itself would stand on another field part
            for s in shifts_m:
                q = p + s * t
                if _inside(reg, q, 25.0) and _clear(gt, q, yaw, 0.0, 20.0):
                    field.append((float(p[0]), float(p[1]), yaw))
                    open_.append((float(q[0]), float(q[1]), yaw))
                    break
    return field, open_


def approach_sequences(scenario: Scenario, world: World, ranges_m: Iterable[float] = APPROACH_RANGES_M,
                       edge_step_m: float = 25.0, shifts_m: Iterable[float] = SHIFTS_M):
    """[(field_poses, open_poses)]: per field-edge piece, the poses of a rover driving straight at the edge
    (farthest first), and the same approach shifted along the edge onto open ground (one shift for all)."""
    gt = world.ground_truth(1.0)
    reg = scenario.region
    ranges_m = sorted(ranges_m, reverse=True)
    out = []
    for mid, n_out, t in _edge_normals(scenario, edge_step_m):
        yaw = math.atan2(-n_out[1], -n_out[0])
        ps = [mid + r * n_out for r in ranges_m]
        if not all(_clear(gt, p, yaw, 0.0, r - 1.0) and _inside(reg, p, 20.0) for p, r in zip(ps, ranges_m)):
            continue
        for s in shifts_m:
            qs = [p + s * t for p in ps]
            if all(_inside(reg, q, 25.0) and _clear(gt, q, yaw, 0.0, 20.0) for q in qs):
                out.append(([(float(p[0]), float(p[1]), yaw) for p in ps],
                            [(float(q[0]), float(q[1]), yaw) for q in qs]))
                break
    return out


def _inside(reg, p, margin):
    return reg.x_min + margin < p[0] < reg.x_max - margin and reg.y_min + margin < p[1] < reg.y_max - margin


def _clear(gt, p, yaw, d0, d1, half_width_m: float = 12.0) -> bool:
    """No field cell in the box from d0 to d1 ahead of p (half_width_m each side)."""
    u = np.linspace(d0, d1, max(2, int(d1 - d0) + 1))
    v = np.linspace(-half_width_m, half_width_m, 13)
    uu, vv = np.meshgrid(u, v)
    x = p[0] + uu * math.cos(yaw) - vv * math.sin(yaw)
    y = p[1] + uu * math.sin(yaw) + vv * math.cos(yaw)
    return not np.any(gt.lookup(gt.rock_field_mask.astype(float), x, y, 0.0) > 0.5)


@dataclasses.dataclass
class FrameCells:
    """Known cells of one frame: channels, range from the rover, truth labels."""

    cost: np.ndarray
    geometric: np.ndarray
    contrast: np.ndarray
    range_m: np.ndarray
    in_field: np.ndarray
    rock: np.ndarray
    x: np.ndarray  # cell centre in map [m]
    y: np.ndarray
    step_ratio: np.ndarray  # the rock score's inputs (StereoCostmap.last_layers), NaN unknown
    contrast_pooled: np.ndarray


def frame_cells(f, core: StereoCostmap, gt, disparity: np.ndarray | None = None,
                geometric: bool = True) -> FrameCells:
    """Channels of one rendered StereoFrame `f` under `core`, with truth labels.

    `disparity` is the frame's SGBM disparity when the caller already has it (`stereo_disparities`); without
    it SGBM runs here. With geometric=False the geometric channel is not computed (NaN): the cost-only
    measurements need one costmap per frame, not two.
    """
    k = np.asarray(f.left_info["K"], float).reshape(3, 3)
    b = float(f.left_info["baseline_m"])
    d = core.disparity(f.left_rgb, f.right_rgb) if disparity is None else disparity
    grid = core.compute_from_disparity(d, f.left_rgb, k, b, f.base_to_left)
    contrast = core.last_contrast
    if geometric:
        geo_core = StereoCostmap(dataclasses.replace(core.config, w_contrast=0.0, contrast_lethal=0.0))
        geo = geo_core.compute_from_disparity(d, f.left_rgb, k, b, f.base_to_left).data
    else:
        geo = np.full(grid.data.shape, np.nan)
    gm = grid_to_map(grid, f.pose[0], f.pose[1], f.pose[3])
    c = gm.cell_centers_map()
    known = np.isfinite(grid.data)
    rng = np.hypot(c[..., 0] - f.pose[0], c[..., 1] - f.pose[1])
    fld = gt.lookup(gt.rock_field_mask.astype(float), c[..., 0], c[..., 1], 0.0) > 0.5
    rock = gt.lookup(gt.rock_mask.astype(float), c[..., 0], c[..., 1], 0.0) > 0.5
    layers = core.last_layers
    return FrameCells(grid.data[known], geo[known], contrast[known], rng[known], fld[known], rock[known],
                      c[..., 0][known], c[..., 1][known], layers["step_ratio"][known], layers["contrast_pooled"][known])


def _matcher_key(config: StereoCostmapConfig) -> tuple:
    """The configuration fields the SGBM disparity depends on."""
    return tuple((fl.name, getattr(config, fl.name)) for fl in dataclasses.fields(config)
                 if fl.name.startswith("sgbm_"))


def stereo_disparities(frames: dict, config: StereoCostmapConfig | None = None) -> dict:
    """SGBM disparity of every frame of `render_frames`' output, once, for several `measure` calls.

    The result records the matcher parameters; `measure` refuses it under a config whose matcher differs.
    """
    core = StereoCostmap(config or StereoCostmapConfig())
    out = {k: [core.disparity(f.left_rgb, f.right_rgb) for f in frames[k]] for k in ("field", "open")}
    out["matcher"] = _matcher_key(core.config)
    return out


def render_frames(scenario: Scenario, world: World | None = None, max_poses: int | None = None) -> dict:
    """{'field': [StereoFrame], 'open': [StereoFrame], 'world': World} of the equal-range protocol."""
    world = world or World.from_scenario(scenario)
    field_poses, open_poses = edge_poses(scenario, world)
    if max_poses is not None and len(field_poses) > max_poses:
        pick = np.linspace(0, len(field_poses) - 1, max_poses).round().astype(int)
        field_poses = [field_poses[i] for i in pick]
        open_poses = [open_poses[i] for i in pick]
    out = {"world": world}
    for kind, poses in (("field", field_poses), ("open", open_poses)):
        out[kind] = [_render(scenario, world, pose) for pose in poses]
    return out


def _render(scenario: Scenario, world: World, pose) -> object:
    x, y, yaw = pose
    sc = dataclasses.replace(scenario, start=dataclasses.replace(scenario.start, x=x, y=y, yaw_rad=yaw))
    sim = Simulation(sc, world=world)
    try:
        return sim.sensor_frame()
    finally:
        sim.close()


def render_sequences(scenario: Scenario, world: World | None = None, max_sequences: int | None = None) -> dict:
    """{'field': [[StereoFrame]], 'open': [[StereoFrame]], 'world': World} of the approach protocol."""
    world = world or World.from_scenario(scenario)
    seqs = approach_sequences(scenario, world)
    if max_sequences is not None and len(seqs) > max_sequences:
        seqs = [seqs[i] for i in np.linspace(0, len(seqs) - 1, max_sequences).round().astype(int)]
    return {"world": world, "field": [[_render(scenario, world, p) for p in f] for f, _ in seqs],
            "open": [[_render(scenario, world, p) for p in o] for _, o in seqs]}


AUC_CHANNELS = ("cost", "geometric", "contrast")
OPEN_COST_QUANTILES = (0.5, 0.95, 0.975)


def measure(frames: dict, config: StereoCostmapConfig | None = None, n_resamples: int = 2000,
            channels: tuple = AUC_CHANNELS, disparities: dict | None = None) -> dict:
    """Per band AUCs of the cost, geometric cost and contrast channels, and lethal precision/recall.

    Each AUC comes with a 95 % bootstrap interval over the poses (`auc_<channel>_ci95`): a field pose and its
    open-ground twin are resampled together (n_resamples; 0 skips the intervals), so the interval says how
    much the figure depends on which edge poses the site happens to offer.

    `channels` narrows the AUCs (and their intervals) to a subset of AUC_CHANNELS; `disparities`
    (`stereo_disparities` under the same matcher parameters) spares SGBM when one set of frames is measured
    under several costmap configs.

    Raises:
        ValueError: an unknown channel, or disparities computed with other matcher parameters.
    """
    unknown = set(channels) - set(AUC_CHANNELS)
    if unknown:
        raise ValueError(f"unknown channels {sorted(unknown)}; expected a subset of {AUC_CHANNELS}")
    gt = frames["world"].ground_truth(1.0)
    core = StereoCostmap(config or StereoCostmapConfig())
    if disparities is not None and disparities.get("matcher") != _matcher_key(core.config):
        raise ValueError("disparities were computed with other SGBM parameters than this config's")
    cells = {k: [frame_cells(f, core, gt, disparity=None if disparities is None else disparities[k][i],
                             geometric="geometric" in channels)
                 for i, f in enumerate(frames[k])] for k in ("field", "open")}
    out = {"n_field_poses": len(frames["field"]), "bands": {}}
    cat = {k: FrameCells(*(np.concatenate([getattr(fc, f.name) for fc in v]) if v else np.zeros(0)
                           for f in dataclasses.fields(FrameCells))) for k, v in cells.items()}
    fl, op = cat["field"], cat["open"]
    n_pairs = min(len(cells["field"]), len(cells["open"]))
    for lo, hi in BANDS_M:
        sf = fl.in_field & (fl.range_m >= lo) & (fl.range_m < hi)
        so = ~op.in_field & (op.range_m >= lo) & (op.range_m < hi)
        band = out["bands"][f"{lo:g}-{hi:g}"] = {
            "n_field": int(sf.sum()), "n_open": int(so.sum()),
            **{f"auc_{ch}": auc(getattr(fl, ch)[sf], getattr(op, ch)[so]) for ch in channels},
            "contrast_q_field": np.nanquantile(fl.contrast[sf], [0.1, 0.5, 0.9]).round(3).tolist() if sf.any() else [],
            "contrast_q_open": np.nanquantile(op.contrast[so], [0.1, 0.5, 0.9]).round(3).tolist() if so.any() else [],
        }
        if n_resamples <= 0:
            continue
        pos = [[getattr(fc, ch)[fc.in_field & (fc.range_m >= lo) & (fc.range_m < hi)] for fc in cells["field"]]
               for ch in channels]
        neg = [[getattr(fc, ch)[~fc.in_field & (fc.range_m >= lo) & (fc.range_m < hi)] for fc in cells["open"]]
               for ch in channels]
        for c, ch in enumerate(channels):
            def stat(idx, c=c):
                return auc(np.concatenate([pos[c][i] for i in idx] or [np.zeros(0)]),
                           np.concatenate([neg[c][i] for i in idx] or [np.zeros(0)]))
            iv = _paired_interval(stat, n_pairs, n_resamples)
            band[f"auc_{ch}_ci95"] = iv["ci95"]
            if "n_defined" in iv:
                band[f"auc_{ch}_ci95_n_defined"] = iv["n_defined"]
    near = fl.range_m < 10.0
    lethal = near & (fl.cost >= core.config.lethal_cost)
    n_rock = int((near & fl.rock).sum())
    out["lethal_precision_10m"] = float((lethal & fl.rock).sum() / lethal.sum()) if lethal.sum() else float("nan")
    out["lethal_recall_10m"] = float((lethal & fl.rock).sum() / n_rock) if n_rock else float("nan")
    out["n_rock_cells_10m"] = n_rock
    # what the global map's prior calibration sees of open ground: the upper quantiles of its observed
    # non-lethal cost, at every range (costmap_updater prices unseen terrain at one of them)
    open_ok = ~op.in_field & (op.cost < core.config.lethal_cost)
    out["open_cost_quantiles"] = {f"{q:g}": float(np.quantile(op.cost[open_ok], q)) if open_ok.any() else float("nan")
                                  for q in OPEN_COST_QUANTILES}
    return out


def lethal_rule_scores(frames: dict, config: StereoCostmapConfig, disparities: dict,
                       rules: Iterable[tuple[float, float]], max_range_m: float = 10.0) -> list[dict]:
    """How each fused lethal rule (contrast_lethal, fused_step_ratio) marks cells, on render_frames' output.

    Per rule, over the cells within `max_range_m` of the rover: on the field-edge frames the lethal
    precision and recall against the true rock mask (rocks taller than the clearance), and on every
    frame the lethal marks per frame on cells that hold no such rock (false marks: each is a wall
    the arcs will not cross; the global map prices it at max_observed_cost). (0, r) is the geometric
    rule alone. `disparities` is stereo_disparities' output under the same matcher parameters.
    """
    return [{"contrast_lethal": float(contrast_lethal), "fused_step_ratio": float(step_ratio),
             **lethal_scores(frames, dataclasses.replace(config, contrast_lethal=float(contrast_lethal),
                                                         fused_step_ratio=float(step_ratio)), disparities, max_range_m)}
            for contrast_lethal, step_ratio in rules]


def lethal_scores(frames: dict, config: StereoCostmapConfig, disparities: dict, max_range_m: float = 10.0,
                  per_frame: bool = False) -> dict:
    """How `config` marks cells lethal within `max_range_m`, on render_frames' output: precision and recall
    against the true rock mask on the field-edge frames, and the false marks (lethal cells with no rock taller
    than the clearance) per field-edge and per open-ground frame. See lethal_rule_scores.

    per_frame adds 'per_frame': the counts of each frame ('true', 'marked', 'rock', 'false_field' per field-edge
    frame, 'false_open' per open-ground twin, in frame order), for paired intervals between rules
    (`lethal_differences`)."""
    gt = frames["world"].ground_truth(1.0)
    if disparities.get("matcher") != _matcher_key(config):
        raise ValueError("disparities were computed with other SGBM parameters than this config's")
    core = StereoCostmap(config)
    frame = {"true": [], "marked": [], "rock": [], "false_field": [], "false_open": []}
    for kind in ("field", "open"):
        for i, f in enumerate(frames[kind]):
            fc = frame_cells(f, core, gt, disparity=disparities[kind][i], geometric=False)
            near = fc.range_m < max_range_m
            lethal = near & (fc.cost >= core.config.lethal_cost)
            frame[f"false_{kind}"].append(int((lethal & ~fc.rock).sum()))
            if kind == "field":
                frame["true"].append(int((lethal & fc.rock).sum()))
                frame["marked"].append(int(lethal.sum()))
                frame["rock"].append(int((near & fc.rock).sum()))
    out = _lethal_summary({k: np.asarray(v, dtype=np.int64) for k, v in frame.items()})
    return {**out, "per_frame": frame} if per_frame else out


def _lethal_summary(frame: dict, field_idx: np.ndarray | None = None, open_idx: np.ndarray | None = None) -> dict:
    """lethal_scores' figures from per-frame counts, over the frames field_idx / open_idx (default all)."""
    fi = np.arange(len(frame["true"])) if field_idx is None else field_idx
    oi = np.arange(len(frame["false_open"])) if open_idx is None else open_idx
    true, marked, rock = (int(np.sum(frame[k][fi])) for k in ("true", "marked", "rock"))
    return {"precision": true / marked if marked else math.nan, "recall": true / rock if rock else math.nan,
            "n_rock_cells": rock,
            "false_marks_per_field_frame": float(np.mean(frame["false_field"][fi])) if len(fi) else math.nan,
            "false_marks_per_open_frame": float(np.mean(frame["false_open"][oi])) if len(oi) else math.nan}


LETHAL_FIGURES = ("precision", "recall", "false_marks_per_field_frame", "false_marks_per_open_frame")


def lethal_differences(a: dict, b: dict, n_resamples: int = 2000) -> dict:
    """b - a for each of LETHAL_FIGURES, with a 95 % bootstrap interval over the poses: two lethal_scores
    results (per_frame=True) of the same frames, a field-edge pose and its open-ground twin resampled together."""
    fa = {k: np.asarray(v, dtype=np.int64) for k, v in a["per_frame"].items()}
    fb = {k: np.asarray(v, dtype=np.int64) for k, v in b["per_frame"].items()}
    n = min(len(fa["true"]), len(fa["false_open"]))
    out = {}
    for fig in LETHAL_FIGURES:
        def stat(idx, fig=fig):
            return _lethal_summary(fb, idx, idx)[fig] - _lethal_summary(fa, idx, idx)[fig]
        out[fig] = _paired_interval(stat, n, n_resamples)
    return out


def choose_lethal_rule(scores: list[dict], min_precision: float, min_recall: float) -> dict:
    """The rule a tune site picks: of those that meet both targets, the fewest false marks per field-edge
    frame (then the higher recall); if none meets them, the best F1."""
    ok = [s for s in scores if s["precision"] >= min_precision and s["recall"] >= min_recall]
    if ok:
        return min(ok, key=lambda s: (s["false_marks_per_field_frame"], -s["recall"]))

    def f1(s):
        p, r = s["precision"], s["recall"]
        return 2 * p * r / (p + r) if p + r > 0 else 0.0
    return max((s for s in scores if math.isfinite(s["precision"]) and math.isfinite(s["recall"])), key=f1,
               default=scores[0])


FUSION_POLICIES = ("single", "newest", "mean")


def measure_fusion(frames: dict, region, config: StereoCostmapConfig | None = None, max_count: int = 4,
                   n_resamples: int = 2000) -> dict:
    """Per band AUCs (cost, contrast) of the map a rover builds while approaching, per fusion policy.

    `frames` is render_sequences' output; `region` the site's (x_min, x_max, y_min, y_max) box. After every frame
    but the first of an approach, the fused map's cells are scored by their range from that frame's pose:
    'single' holds that frame's cells only (the memoryless local costmap), 'newest' and 'mean' every cell seen so
    far in the approach, fused as planning/cell_fusion.py does it. `mean_minus_single` is the AUC gain of 'mean'
    over 'single' with a paired 95 % bootstrap interval over the approaches (n_resamples).
    """
    gt = frames["world"].ground_truth(1.0)
    core = StereoCostmap(config or StereoCostmapConfig())
    lethal = core.config.lethal_cost
    x0, x1, y0, y1 = region
    grid = Grid2D(np.zeros((int(math.ceil(y1 - y0)), int(math.ceil(x1 - x0))), np.float32), 1.0, x0, y0, 0.0)
    n_cells = grid.data.size
    centres = grid.cell_centers_map().reshape(-1, 2)
    in_field = gt.lookup(gt.rock_field_mask.astype(float), centres[:, 0], centres[:, 1], 0.0) > 0.5
    scored = {p: {k: [] for k in ("field", "open")} for p in FUSION_POLICIES}
    for kind in ("field", "open"):
        for seq in frames[kind]:
            fused = {p: {ch: CellFusion(n_cells, "mean" if p == "mean" else "newest", max_count,
                                        lethal if ch == "cost" else 1e9) for ch in ("cost", "contrast")}
                     for p in FUSION_POLICIES}
            for k, f in enumerate(seq):
                fc = frame_cells(f, core, gt, geometric=False)  # fusion scores cost and contrast only
                i, j, inside = grid.world_to_cell(np.stack([fc.x, fc.y], axis=1))
                flat = (i * grid.data.shape[1] + j)[inside]
                for ch, v in (("cost", np.minimum(fc.cost[inside], lethal)), ("contrast", fc.contrast[inside])):
                    ok = np.isfinite(v)
                    cells, inv = np.unique(flat[ok], return_inverse=True)
                    vals = np.bincount(inv, v[ok]) / np.bincount(inv)
                    for p in FUSION_POLICIES:
                        if p == "single":
                            fused[p][ch] = CellFusion(n_cells, "newest", max_count, lethal)
                        fused[p][ch].add(cells, vals)
                if k == 0:
                    continue
                rng = np.hypot(centres[:, 0] - f.pose[0], centres[:, 1] - f.pose[1])
                near = np.flatnonzero(rng < BANDS_M[-1][1])
                for p in FUSION_POLICIES:
                    scored[p][kind].append((fused[p]["cost"].value[near], fused[p]["contrast"].value[near], rng[near],
                                            in_field[near]))
    n_seq = len(frames["field"])
    per_frame = len(frames["field"][0]) - 1 if n_seq else 0  # scored frames per approach
    out = {"n_sequences": n_seq, "max_count": max_count, "bands": {}}
    for lo, hi in BANDS_M:
        band = out["bands"][f"{lo:g}-{hi:g}"] = {}
        # per approach: the scored cells of its frames (field cells of the field run, open cells of its twin)
        cells = {p: {ch: ([np.concatenate([v[ci][(v[2] >= lo) & (v[2] < hi) & v[3] & np.isfinite(v[ci])]
                                           for v in scored[p]["field"][a * per_frame:(a + 1) * per_frame]])
                           for a in range(n_seq)],
                          [np.concatenate([v[ci][(v[2] >= lo) & (v[2] < hi) & ~v[3] & np.isfinite(v[ci])]
                                           for v in scored[p]["open"][a * per_frame:(a + 1) * per_frame]])
                           for a in range(n_seq)])
                     for ci, ch in enumerate(("cost", "contrast"))} for p in FUSION_POLICIES}

        def auc_of(p, ch, idx):
            pos, neg = cells[p][ch]
            return auc(np.concatenate([pos[a] for a in idx] or [np.zeros(0)]),
                       np.concatenate([neg[a] for a in idx] or [np.zeros(0)]))

        everything = np.arange(n_seq)
        for p in FUSION_POLICIES:
            pos, neg = cells[p]["cost"]
            band[p] = {"auc_cost": auc_of(p, "cost", everything), "auc_contrast": auc_of(p, "contrast", everything),
                       "n_field": int(sum(x.size for x in pos)), "n_open": int(sum(x.size for x in neg))}
        band["mean_minus_single"] = {ch: _paired_interval(lambda idx, ch=ch: auc_of("mean", ch, idx)
                                                          - auc_of("single", ch, idx), n_seq, n_resamples)
                                     for ch in ("cost", "contrast")}
    return out


def _paired_interval(stat, n: int, n_resamples: int = 2000, seed: int = 0) -> dict:
    """The statistic and its 95 % percentile bootstrap interval over n pairs (a field pose or approach and
    its open-ground twin resampled together: scipy.stats.bootstrap, paired).

    Where some resamples leave the statistic undefined (e.g. no pose of a resample sees field cells in a
    band), scipy's interval is NaN; the interval is then taken over the resamples where it is defined, and
    `n_defined` says how many of the n_resamples those were.
    """
    import warnings

    from scipy.stats import DegenerateDataWarning, bootstrap

    value = float(stat(np.arange(n)))
    if n < 2 or not np.isfinite(value):
        return {"value": value, "ci95": [float("nan"), float("nan")]}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DegenerateDataWarning)  # handled below
        res = bootstrap((np.arange(n),), lambda idx: stat(np.asarray(idx, int)), vectorized=False, paired=True,
                        n_resamples=n_resamples, confidence_level=0.95, method="percentile",
                        random_state=np.random.default_rng(seed))
    if np.isfinite(res.confidence_interval.low) and np.isfinite(res.confidence_interval.high):
        return {"value": value, "ci95": [float(res.confidence_interval.low), float(res.confidence_interval.high)]}
    draws = np.array([stat(idx) for idx in np.random.default_rng(seed).integers(0, n, (n_resamples, n))])
    draws = draws[np.isfinite(draws)]
    ci = np.percentile(draws, [2.5, 97.5]) if draws.size else [float("nan")] * 2
    return {"value": value, "ci95": [float(ci[0]), float(ci[1])], "n_defined": int(draws.size)}


def mark_shares(frames: dict, config: StereoCostmapConfig, disparities: dict, radius_m: float = 3.0,
                min_observed: int = 10, max_range_m: float = 10.0) -> dict:
    """How densely stereo marks a field's seen edge lethal, per frame of render_frames' output.

    The global map's field-evidence floor (planning/global_costmap.py, step 6) reads the share of lethal
    marks among a window's observed cells. Per field-edge frame, over its known cells within `max_range_m`
    of the rover: 'window' is the floor's figure, the largest lethal share of a (2 radius_m + 1) m square
    window of 1 m map cells (the global map's resolution; a cell is lethal when the mean of its samples is,
    as there, and a window needs `min_observed` observed cells) centred on a field cell; 'frame' is the
    lethal share of the frame's field cells, one window as large as the view; 'step_q90' is the 0.9
    quantile of those cells' step ratio (the step over the lethal step at the cell's range: how tall the
    rocks stereo sees are, whatever the lethal rule). Per open-ground twin the same over its cells outside
    every field. NaN where a frame has too few cells. Returns {'field': {'frame': [...], 'window': [...],
    'step_q90': [...]}, 'open': {...}} in frame order.
    """
    gt = frames["world"].ground_truth(1.0)
    if disparities.get("matcher") != _matcher_key(config):
        raise ValueError("disparities were computed with other SGBM parameters than this config's")
    if not (radius_m >= 0 and min_observed >= 1 and max_range_m > 0):
        raise ValueError(f"need radius_m >= 0, min_observed >= 1, max_range_m > 0; got {radius_m}, "
                         f"{min_observed}, {max_range_m}")
    core = StereoCostmap(config)
    half = int(round(radius_m))
    out = {}
    for kind in ("field", "open"):
        shares = {"frame": [], "window": [], "step_q90": []}
        for i, f in enumerate(frames[kind]):
            fc = frame_cells(f, core, gt, disparity=disparities[kind][i], geometric=False)
            near = fc.range_m < max_range_m
            target = near & fc.in_field if kind == "field" else near & ~fc.in_field
            lethal = fc.cost >= core.config.lethal_cost
            enough = target.sum() >= min_observed
            shares["frame"].append(float(lethal[target].mean()) if enough else math.nan)
            step = fc.step_ratio[target]
            step = step[np.isfinite(step)]
            shares["step_q90"].append(float(np.quantile(step, 0.9)) if enough and step.size else math.nan)
            # the frame's cells on 1 m map cells, as the global map takes them (the mean of the samples)
            ix, iy = np.floor(fc.x[near]).astype(np.int64), np.floor(fc.y[near]).astype(np.int64)
            if ix.size == 0:
                shares["window"].append(math.nan)
                continue
            ix, iy = ix - ix.min() + half, iy - iy.min() + half
            shape = (int(iy.max()) + half + 1, int(ix.max()) + half + 1)
            n = np.zeros(shape)
            np.add.at(n, (iy, ix), 1.0)
            total = np.zeros(shape)
            np.add.at(total, (iy, ix), fc.cost[near])
            is_target = np.zeros(shape)
            np.add.at(is_target, (iy, ix), target[near].astype(float))
            seen = n > 0
            cell_lethal = seen & (np.divide(total, n, out=np.zeros(shape), where=seen) >= core.config.lethal_cost)
            share, has = window_lethal_share(seen, cell_lethal, half, min_observed)
            ok = has & seen & (is_target > 0.5 * n)
            shares["window"].append(float(np.max(share[ok])) if ok.any() else math.nan)
        out[kind] = shares
    return out
