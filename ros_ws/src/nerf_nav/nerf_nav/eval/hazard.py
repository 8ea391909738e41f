"""How well each NeRF feature tells a rock field from its surroundings (AUC per feature).

Cells: every 1 m cell of the region; positives are inside a rock field, negatives are
outside it but within `ring_m` of it (the ground a detour would use), and, in `auc_all`,
every cell outside it (the ground a map-wide cost model must tell it from). `median_ratio`:
a non-negative hazard feature's median in the field over its median outside. Compared: the
paper's regressors (each cell's mean ray colour and mean ray height) and the hazard
features of planning/hazard_features.py.
"""
from __future__ import annotations

import numpy as np
from scipy import ndimage

from nerf_nav.eval.perception import auc
from nerf_nav.nerf.map import NerfMap
from nerf_nav.planning.clusters import feature_rays
from nerf_nav.planning.hazard_features import NAMES, hazard_features
from nerf_nav.sim.scenario import Scenario
from nerf_nav.sim.world import World


def feature_aucs(nerf: NerfMap, scenario: Scenario, ring_m: float = 40.0, window_m: float = 5.0) -> dict:
    r = scenario.region
    phi = nerf.feature_raster(r.x_min, r.y_min, r.x_max, r.y_max, 1.0)
    truth = World.from_scenario(scenario).ground_truth(1.0)
    field = truth.rock_field_mask
    if field.shape != phi.shape[:2]:
        raise ValueError(f"truth {field.shape} and feature raster {phi.shape[:2]} differ")
    ring = ndimage.binary_dilation(field, iterations=int(ring_m)) & ~field
    rays = feature_rays(phi, np.float64)
    channels = {"mean_colour (paper)": rays[..., :3].mean(axis=(-1, -2)),
                "mean_height (paper)": -rays[..., 3].mean(axis=-1)}
    hf = hazard_features(phi, 1.0, window_m)
    channels.update({n: hf[..., i] for i, n in enumerate(NAMES)})
    other = ~field
    return {"n_field": int(field.sum()), "n_ring": int(ring.sum()), "n_other": int(other.sum()), "ring_m": ring_m,
            "map_hash": nerf.map_hash,
            "auc": {k: round(auc(v[field], v[ring]), 3) for k, v in channels.items()},
            "auc_all": {k: round(auc(v[field], v[other]), 3) for k, v in channels.items()},
            "median_ratio": {k: round(float(np.median(channels[k][field]) / np.median(channels[k][other])), 2)
                             for k in NAMES if np.median(channels[k][other]) > 0}}
