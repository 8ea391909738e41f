#!/usr/bin/env python3
"""Micro-benchmarks of the NeRF core on this machine (profile before optimising).

    scripts/bench_nerf.py [--threads 2] [--size-x 600 --size-y 300] [--capture DIR]

Times, for a default-config field over a size-x by size-y metre AABB (random grid
values; speed does not depend on them): one training step (render + backward +
fused Adam) at the default rays per step, volume rendering of camera rays, and
the feature raster of every 1 m cell (target: 600 m x 300 m in <= 60 s). Prints JSON.
"""
from __future__ import annotations

import argparse
import json
import sys
import time

import numpy as np
import torch


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--threads", type=int, default=None)
    p.add_argument("--size-x", type=float, default=600.0)
    p.add_argument("--size-y", type=float, default=300.0)
    p.add_argument("--steps", type=int, default=10)
    p.add_argument("--capture", default=None, help="time training steps on this capture instead of random rays")
    args = p.parse_args(argv)
    if args.threads:
        torch.set_num_threads(args.threads)
    from nerf_nav.nerf.evaluate import cpu_name
    from nerf_nav.nerf.map import NerfMap
    from nerf_nav.nerf.model import TerrainField
    from nerf_nav.nerf.train import PRESETS, _make_optimizer

    cfg = PRESETS["default"]
    aabb = np.array([[0.0, 0.0, -8.0], [args.size_x, args.size_y, 8.0]])
    torch.manual_seed(0)
    field = TerrainField(aabb, cfg.model)
    with torch.no_grad():
        for g in list(field.height_grids) + list(field.color_grids):
            g.normal_(0.0, 0.05)
    opt = _make_optimizer(field, cfg)
    gen = torch.Generator().manual_seed(0)
    n = cfg.rays_per_step
    if args.capture:
        from nerf_nav.nerf.capture import load_capture
        from nerf_nav.nerf.train import RayBatchSource

        cap = load_capture(args.capture, with_depth=False)
        src = RayBatchSource.from_capture(cap, cap.indices("train"), torch.device("cpu"))
        batches = [src.sample(n, gen) for _ in range(args.steps)]
    else:
        # cameras 50-150 m above the terrain, looking down at 45 deg
        o = torch.rand(n, 3, generator=gen) * torch.tensor([args.size_x, args.size_y, 100.0]) + torch.tensor([0, 0, 50.0])
        d = torch.nn.functional.normalize(torch.randn(n, 3, generator=gen) * 0.2 + torch.tensor([0.7, 0.0, -0.7]), dim=-1)
        batches = [(o, d, torch.rand(n, 3, generator=gen))] * args.steps
    times = {"fwd": [], "bwd": [], "adam": []}
    for o, d, rgb in batches:
        t0 = time.perf_counter()
        out = field.render_rays(o, d, 30.0, perturb=True, generator=gen)
        loss = (out.rgb - rgb).square().mean() + 0.01 * field.height_tv()
        t1 = time.perf_counter()
        opt.zero_grad(set_to_none=True)
        loss.backward()
        t2 = time.perf_counter()
        opt.step()
        t3 = time.perf_counter()
        times["fwd"].append(t1 - t0)
        times["bwd"].append(t2 - t1)
        times["adam"].append(t3 - t2)
    nmap = NerfMap(field, 30.0, device="cpu")
    t0 = time.perf_counter()
    k = np.array([[277.0, 0, 160.0], [0, 277.0, 120.0], [0, 0, 1]])
    c2w = np.eye(4)
    c2w[:3, 3] = [args.size_x / 2, args.size_y / 2, 100.0]
    nmap.render_views(c2w[None], k, 320, 240)
    render_s = time.perf_counter() - t0
    t0 = time.perf_counter()
    phi = nmap.feature_raster(0.0, 0.0, args.size_x, args.size_y, 1.0)
    feat_s = time.perf_counter() - t0
    med = {k: float(np.median(v[1:] if len(v) > 1 else v)) for k, v in times.items()}
    result = {
        "cpu": cpu_name(),
        "rays_per_step": n,
        "samples_per_ray": cfg.model.n_search_samples + cfg.model.n_samples,
        "n_params": field.n_params(),
        "step_s": sum(med.values()),
        "step_breakdown_s": med,
        "render_320x240_s": render_s,
        "feature_raster_s": feat_s,
        "feature_raster_shape": list(phi.shape),
        "features_per_s": phi.shape[0] * phi.shape[1] / feat_s,
    }
    print(json.dumps(result, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
