"""Where a run's true cost came from: inside a rock field or on the way around it.

A run's true cost (sim/rover.py) is one contact cost per rock touched plus the terrain
cost C* (no lethal term) integrated along the path. `route_breakdown` splits the
terrain part of a recorded trajectory into what was driven inside a scenario rock field
and what was driven outside, and says how close the route came to a field. So a method
that avoids a field by a long detour (cost outside, distance up) reads apart from one
that cuts through it (cost inside, contacts up).

Approximation: the summaries record the pose once per sensor period (several metres at
speed), and the path between two poses is taken as their chord, resampled every
`step_m`; the rover drove an arc. `terrain_cost + contacts` therefore differs from the
recorded `true_cost`, most where a route crosses a field's edge; the breakdown keeps that
residual per run, and each group's median and largest, so a reader can see by how much.

Pricing: the runs' own simulator parameters (`sim_pricing`: config/sim_node.yaml's
cost_cell_m and rover.rock_contact_cost, under the overrides a run was given), so a
sweep with other simulator parameters is priced as it was driven. A run names its
override file by the sha256 its summary records (`params_sha256`); `run_param_files`
finds that file among the ones the caller knows (a file edited since the run has
another hash: the caller then falls back, and says so).
"""
from __future__ import annotations

from collections.abc import Callable, Mapping
from pathlib import Path

import numpy as np
from scipy import ndimage

from nerf_nav.errors import ConfigError, NerfNavError
from nerf_nav.sim.world import GroundTruth, GroundTruthConfig


def _sim_value(params: dict, dotted: str):
    """A sim_node parameter of a ros__parameters dict, nested (rover: {x: ..}) or dotted ('rover.x')."""
    if dotted in params:
        return params[dotted]
    head, _, rest = dotted.partition(".")
    return _sim_value(params[head], rest) if rest and isinstance(params.get(head), dict) else None


#: the sections of a ROS parameter file that apply to the simulator, in increasing precedence
SIM_SECTIONS = ("/**", "sim_node", "/sim_node")


def sim_pricing(param_files=()) -> tuple[float, float]:
    """(cost_cell_m [m], rock_contact_cost [cost per contact]) the simulator priced runs with:
    config/sim_node.yaml, then each file of `param_files` (a run's --params overrides) in order,
    each file's wildcard section ('/**') before its node sections. A missing file, a
    non-mapping or a non-positive value is a ConfigError naming the file it came from."""
    import yaml

    from nerf_nav.paths import node_params

    values: dict[str, tuple] = {}  # key -> (value, file)
    for f in (node_params("sim_node"), *param_files):
        try:
            doc = yaml.safe_load(Path(f).read_text()) or {}
        except (OSError, yaml.YAMLError) as exc:
            raise ConfigError(f"sim parameters {f}: {exc}") from exc
        if not isinstance(doc, dict):
            raise ConfigError(f"sim parameters {f}: not a mapping of node sections")
        for section in SIM_SECTIONS:
            node = doc.get(section) or {}
            params = node.get("ros__parameters") or {} if isinstance(node, dict) else None
            if not isinstance(params, dict):
                raise ConfigError(f"sim parameters {f}: {section}.ros__parameters is not a mapping")
            for key in ("cost_cell_m", "rover.rock_contact_cost"):
                v = _sim_value(params, key)
                if v is not None:
                    values[key] = (v, f)
    out = []
    for key in ("cost_cell_m", "rover.rock_contact_cost"):
        raw, f = values.get(key, (None, node_params("sim_node")))
        try:
            v = float(raw)
        except (TypeError, ValueError):
            raise ConfigError(f"sim parameter {key} ({f}) is {raw!r}, not a number") from None
        if not (np.isfinite(v) and (v > 0 if key == "cost_cell_m" else v >= 0)):
            raise ConfigError(f"sim parameter {key} ({f}) must be {'> 0' if key == 'cost_cell_m' else '>= 0'}, "
                              f"got {v}")
        out.append(v)
    return out[0], out[1]


def field_distance_m(gt: GroundTruth) -> np.ndarray:
    """(H, W) distance [m] from each cell centre to the nearest rock-field cell (0 inside)."""
    if not gt.rock_field_mask.any():
        return np.full(gt.shape, np.inf)
    return ndimage.distance_transform_edt(~gt.rock_field_mask) * gt.resolution_m


def resample_path(xy: np.ndarray, step_m: float) -> tuple[np.ndarray, np.ndarray]:
    """Points at the middle of pieces at most `step_m` long along the polyline `xy` (N, 2),
    and each piece's length [m]."""
    xy = np.asarray(xy, dtype=np.float64)
    if xy.ndim != 2 or xy.shape[1] != 2:
        raise ValueError(f"path must be (N, 2) x, y, got shape {xy.shape}")
    if not np.isfinite(xy).all():
        raise ValueError("path has non-finite points")
    if not step_m > 0:
        raise ValueError(f"step_m must be > 0, got {step_m}")
    if len(xy) < 2:
        return np.zeros((0, 2)), np.zeros(0)
    seg = np.diff(xy, axis=0)
    length = np.hypot(seg[:, 0], seg[:, 1])
    n = np.maximum(1, np.ceil(length / step_m).astype(int))
    idx = np.repeat(np.arange(len(seg)), n)
    first = np.cumsum(n) - n
    frac = (np.arange(idx.size) - first[idx] + 0.5) / n[idx]
    return xy[idx] + frac[:, None] * seg[idx], (length / n)[idx]


def route_breakdown(trajectory, gt: GroundTruth, step_m: float = 0.25, dist: np.ndarray | None = None) -> dict:
    """Split a trajectory's terrain cost into inside / outside the rock fields.

    trajectory: rows (t, x, y, ...) as in a run's summary.json. Points outside the
    grid are counted in `off_grid_m` and priced nowhere. `min_field_distance_m` is None on a
    site without rock fields. `dist`: `field_distance_m(gt)`,
    passed in when many runs share one ground truth.
    """
    traj = np.asarray(trajectory, dtype=np.float64)
    if traj.ndim != 2 or traj.shape[1] < 3:
        raise ValueError(f"trajectory must be rows of (t, x, y, ...), got shape {traj.shape}")
    pts, ds = resample_path(traj[:, 1:3], step_m)
    r, c = gt.cell_of(pts[:, 0], pts[:, 1])
    on = (r >= 0) & (r < gt.shape[0]) & (c >= 0) & (c < gt.shape[1])
    r, c, d_on = r[on], c[on], ds[on]
    inside = gt.rock_field_mask[r, c]
    cost = gt.passable_cost[r, c].astype(np.float64) * d_on
    dist = field_distance_m(gt) if dist is None else dist
    near = dist[r, c]
    return {"path_m": float(ds.sum()), "field_m": float(d_on[inside].sum()),
            "terrain_cost_field": float(cost[inside].sum()), "terrain_cost_outside": float(cost[~inside].sum()),
            "min_field_distance_m": float(near.min()) if near.size and np.isfinite(near.min()) else None,
            "off_grid_m": float(ds[~on].sum())}


def run_param_files(summary: dict, known: Mapping[str, Path]) -> tuple[Path, ...] | None:
    """The parameter override files a run was given, found by the sha256 its summary records
    (`params_sha256`) among `known` (sha256 -> file): () when it had none (None recorded), None
    when that is not known: the summary predates the record, or no known file has the hash (the
    file was edited or removed since). The caller decides how to price those."""
    if "params_sha256" not in summary:
        return None
    sha = summary["params_sha256"]
    if sha is None:
        return ()
    return (Path(known[sha]),) if sha in known else None


def run_breakdown(summary: dict, gt: GroundTruth, step_m: float = 0.25, dist: np.ndarray | None = None,
                  contact_cost: float = GroundTruthConfig().rock_contact_cost) -> dict:
    """`route_breakdown` of one run's summary.json, with its outcome, contacts and the residual of
    terrain cost + contacts against the recorded true cost. A passable rock costs `contact_cost`
    per contact; the hazardous rock that stops a stuck run counts as a collision and costs
    nothing (sim/rover.py), so it is left out of the sum."""
    for key in ("trajectory", "true_cost", "collisions", "outcome"):
        if key not in summary:
            raise ValueError(f"run summary {summary.get('run', '?')!r} has no {key!r}")
    true_cost = float(summary["true_cost"])
    if not np.isfinite(true_cost):
        raise ValueError(f"run summary {summary.get('run', '?')!r}: true_cost is {summary['true_cost']!r}")
    b = route_breakdown(summary["trajectory"], gt, step_m, dist)
    stuck = bool(summary.get("stuck", summary["outcome"] == "stuck"))
    passable = max(0, int(summary["collisions"]) - int(stuck))
    total = b["terrain_cost_field"] + b["terrain_cost_outside"] + contact_cost * passable
    return {"run": summary.get("run"), "method": summary.get("method"), "seed": summary.get("seed"),
            "map_hash": summary.get("map_hash"), "outcome": summary["outcome"], "stuck": stuck,
            "true_cost": true_cost, "collisions": int(summary["collisions"]),
            "field_collisions": int(summary.get("field_collisions", 0)), **b,
            "true_cost_residual": true_cost - total}


def _median(values: list) -> float | None:
    """Median of the values that are not None (None if there are none)."""
    kept = [v for v in values if v is not None]
    return float(np.median(kept)) if kept else None


def summarise(rows: list[dict]) -> dict:
    """Per-method medians of a group of `run_breakdown` rows, and how many runs entered a field."""
    keys = ("true_cost", "path_m", "field_m", "terrain_cost_field", "terrain_cost_outside",
            "min_field_distance_m", "collisions", "true_cost_residual")
    out = {}
    for method in sorted({r["method"] for r in rows}):
        mine = [r for r in rows if r["method"] == method]
        out[method] = {"n": len(mine), "entered_field": sum(r["field_m"] > 0 for r in mine),
                       "reached": sum(r["outcome"] == "reached" for r in mine),
                       "stuck_on_field_rock": sum(r["stuck"] and r["field_collisions"] > 0 for r in mine),
                       "max_abs_true_cost_residual": max(abs(r["true_cost_residual"]) for r in mine),
                       **{f"median_{k}": _median([r[k] for r in mine]) for k in keys}}
    return out


def breakdown_runs(sources: list[tuple[str, str, list[dict]]], truth, step_m: float = 0.25, skipped=None,
                   contact_cost: float | Callable[[dict], float] = GroundTruthConfig().rock_contact_cost) -> dict:
    """Group the terminal runs of several results directories and break each one down.

    sources: (label, directory, run summaries) per results directory; labels must differ.
    truth(summary) -> GroundTruth of that run's site and seed (the caller caches it).
    skipped(summary, error): called for a run that cannot be broken down (a bad trajectory, a
    missing field or site); the run is left out, the rest go on. contact_cost: the runs' cost per
    passable-rock contact (`sim_pricing`), or a function of a run's summary that gives its own. Groups are keyed
    '<label>/<site>/<map hash>', each with its runs and `summarise` of them.
    """
    labels = [label for label, _, _ in sources]
    if len(set(labels)) != len(labels):
        raise ValueError(f"results labels must differ, got {labels}")
    groups: dict[str, dict] = {}
    dists: dict[int, tuple[GroundTruth, np.ndarray]] = {}  # holds each truth, so its id stays its own
    for label, directory, summaries in sources:
        for s in summaries:
            try:
                gt = truth(s)
                if id(gt) not in dists:
                    dists[id(gt)] = (gt, field_distance_m(gt))
                row = run_breakdown(s, gt, step_m, dists[id(gt)][1],
                                    contact_cost(s) if callable(contact_cost) else contact_cost)
            except (NerfNavError, ValueError, KeyError, TypeError, OSError) as exc:
                if skipped is None:
                    raise
                skipped(s, exc)
                continue
            name = f"{label}/{s.get('scenario')}/{s.get('map_hash') or 'n/a'}"
            groups.setdefault(name, {"dir": directory, "label": label, "scenario": s.get("scenario"),
                                     "map_hash": s.get("map_hash"), "runs": []})["runs"].append(row)
    for g in groups.values():
        g["runs"].sort(key=lambda r: (str(r["method"]), r["seed"] if r["seed"] is not None else -1))
        g["methods"] = summarise(g["runs"])
    return groups
