#!/usr/bin/env python3
"""Replay a recorded nerf-nav bag, or re-run its planning on the recorded sensors.

  scripts/replay.py BAG [--rate R | --max] [--topics T ...] [--loop] [--domain-id N]
      Republish every (or the chosen) recorded topic with its contract QoS (latched
      topics stay latched), at R x the recorded timing (--max: as fast as possible).
      /clock is republished from the bag, so use_sim_time nodes follow it.

  scripts/replay.py BAG --rerun [--map FILE] [--tolerance T] [--domain-id N]
      Start fresh stereo_costmap + costmap_updater + global_planner + arc_selector
      (+ nerf_server) in an isolated graph, feed them the recorded sensor frames one
      at a time (lockstep) and compare their /cmd_vel_stamped with the recorded one.
      Exit status 0 when every command matches within the tolerance, 1 otherwise.

A missing, corrupt or truncated bag is a one-line error naming the file (exit 2).
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

from nerf_nav.bag.writer import BagError


def parse_args(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("bag", type=Path)
    speed = ap.add_mutually_exclusive_group()
    speed.add_argument("--rate", type=float, default=1.0, help="playback rate (1.0 = recorded timing)")
    speed.add_argument("--max", action="store_true", help="as fast as possible")
    ap.add_argument("--topics", nargs="+", help="only these topics")
    ap.add_argument("--loop", action="store_true", help="replay again and again until Ctrl-C")
    ap.add_argument("--domain-id", type=int, default=None, help="ROS_DOMAIN_ID (default: env, else 0 / 43 for --rerun)")
    ap.add_argument("--wait-s", type=float, default=3.0, help="wait for subscribers before playing (discovery takes 0.5-3 s on a loaded machine) [s]")
    ap.add_argument("--rerun", action="store_true", help="re-run the planning nodes on the recorded sensors")
    ap.add_argument("--map", type=Path, help="--rerun: NeRF map (default: the recorded one, or data/maps/<scenario>.nerfmap)")
    ap.add_argument("--tolerance", type=float, default=1e-3, help="--rerun: max |v| and |omega| difference")
    ap.add_argument("--frame-timeout-s", type=float, default=60.0, help="--rerun: wait for each answer [s]")
    ap.add_argument("--log-dir", type=Path, help="--rerun: node logs (default runs/rerun-<bag name>)")
    return ap.parse_args(argv)


def main(argv=None) -> int:
    args = parse_args(argv)
    try:
        if args.rerun:
            from nerf_nav.bag.rerun import rerun

            return rerun(args.bag, map_arg=args.map, tolerance=args.tolerance, frame_timeout_s=args.frame_timeout_s,
                         domain_id=args.domain_id, log_dir=args.log_dir)
        from nerf_nav.bag.playback import play

        return play(args.bag, rate=None if args.max else args.rate, topics=args.topics, loop=args.loop,
                    domain_id=args.domain_id, wait_s=args.wait_s)
    except BagError as exc:
        print(f"replay: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
