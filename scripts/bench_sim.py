#!/usr/bin/env python3
"""Benchmark of the simulator core (speed targets; not a test).

Prints: world generation time, stereo pair + left depth at 320x240 (target <= 100 ms
on one core), the aerial capture of 200 images at 320x240 (target <= 120 s), and the
rover physics step. Run `LP_NUM_THREADS=1 python scripts/bench_sim.py` for the
one-core figure (llvmpipe otherwise uses every core). Wall times suffer when other
processes share the CPU; the CPU time of the process (all threads) is the steadier figure.

Usage: python scripts/bench_sim.py [--scenario small_rocks] [--frames 30] [--aerial 200] [--out FILE]

--out writes the figures as JSON (docs/results/bench_sim.json is the committed one, which
`scripts/write_results.py` renders into README.md and docs/sim.md).
"""
from __future__ import annotations

import argparse
import datetime
import json
import os
import platform
import statistics
import tempfile
import time

import numpy as np

from nerf_nav.sim.aerial import capture_aerial
from nerf_nav.sim.scenario import load_scenario
from nerf_nav.sim.simulation import Simulation, SimulationConfig
from nerf_nav.sim.world import World


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--scenario", default="small_rocks")
    ap.add_argument("--frames", type=int, default=30, help="stereo frames to time")
    ap.add_argument("--aerial", type=int, default=200, help="aerial images to time (0 = skip)")
    ap.add_argument("--out", help="write the figures to this JSON file")
    args = ap.parse_args()
    print(f"LP_NUM_THREADS={os.environ.get('LP_NUM_THREADS', '(unset: all cores)')}, cpus={os.cpu_count()}")
    result = {"scenario": args.scenario, "frames": args.frames, "cpus": os.cpu_count(),
              "lp_num_threads": os.environ.get("LP_NUM_THREADS", ""), "cpu": platform.processor() or platform.machine(),
              "date": datetime.date.today().isoformat(), "load_1min": round(os.getloadavg()[0], 2), "stereo": {}}

    sc = load_scenario(args.scenario)
    t = time.perf_counter()
    world = World.from_scenario(sc)
    t_world = time.perf_counter() - t
    t = time.perf_counter()
    world.ground_truth(1.0)
    t_gt = time.perf_counter() - t
    print(f"world {sc.name}: {t_world:.2f} s ({len(world.rocks)} rocks), ground truth 1 m: {t_gt:.2f} s")
    result.update(world_s=t_world, rocks=len(world.rocks), ground_truth_1m_s=t_gt)

    t = time.perf_counter()
    sim = Simulation(sc, SimulationConfig(), world=world)
    result["renderer_s"] = time.perf_counter() - t
    print(f"renderer: {sim.renderer.gl_renderer} (created in {result['renderer_s']:.2f} s)")
    result["renderer"] = str(sim.renderer.gl_renderer)
    sim.sensor_frame()  # shader compilation, first uploads
    field_x = min(p[0] for f in sc.rock_fields for p in f.outline()) if sc.rock_fields else sc.start.x
    # two drives: open terrain from the start, and from 20 m before the rock field into it
    # (the heaviest views: thousands of rocks in sight)
    for label, x0 in (("open terrain", sc.start.x), ("into the rock field", field_x - 20.0)):
        sim.rover.x, sim.rover.y, sim.rover.yaw = x0, sc.start.y, 0.0
        sim.rover.stuck = False
        times, cpu = [], []
        for i in range(args.frames):
            sim.apply_command(2.0, 0.05 * np.sin(i / 3))
            sim.advance(1.0)
            t, c = time.perf_counter(), time.process_time()
            sim.sensor_frame()
            times.append(time.perf_counter() - t)
            cpu.append(time.process_time() - c)
        ms = [1000 * x for x in times]
        print(f"stereo pair + depth 320x240, {label} (x {x0:.0f} -> {sim.rover.x:.0f} m): wall median "
              f"{statistics.median(ms):.1f} ms, p90 {np.percentile(ms, 90):.1f} ms, max {max(ms):.1f} ms; "
              f"CPU time (all threads) median {1000 * statistics.median(cpu):.1f} ms (target <= 100 ms)")
        result["stereo"][label] = {"wall_median_ms": statistics.median(ms), "wall_p90_ms": float(np.percentile(ms, 90)),
                                   "wall_max_ms": max(ms), "cpu_median_ms": 1000 * statistics.median(cpu)}

    t = time.perf_counter()
    n = 2000
    for _ in range(n):
        sim.rover.step(1.0, 0.0, 0.05)
    result["physics_step_ms"] = 1e3 * (time.perf_counter() - t) / n
    print(f"rover physics step: {result['physics_step_ms']:.2f} ms")
    sim.close()

    if args.aerial:
        with tempfile.TemporaryDirectory() as d:
            cap = capture_aerial(world, d, n_images=args.aerial, width=320, height=240)
            print(f"aerial capture {args.aerial} images 320x240 (render + PNG/NPY write): {cap.seconds:.1f} s "
                  f"(target <= 120 s for 200)")
            result.update(aerial_images=args.aerial, aerial_s=cap.seconds)
    if args.out:
        with open(args.out, "w") as f:
            json.dump(result, f, indent=1)
            f.write("\n")
        print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
