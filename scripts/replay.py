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
import json
import os
import sys
import time
from pathlib import Path

from nerf_nav.bag.reader import iter_raw, open_reader
from nerf_nav.bag.replay import load_recorded_run, schedule
from nerf_nav.bag.writer import BagError
from nerf_nav.contract import TOPICS
from nerf_nav.paths import REPO_ROOT, scenario_path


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


def _profiles():
    from nerf_nav.nodes import qos

    return {"sensor": qos.SENSOR, "reliable": qos.RELIABLE, "local_costmap": qos.LOCAL_COSTMAP,
            "latched": qos.LATCHED, "clock": qos.CLOCK}


def _publishers(node, topics):
    """Publishers with the contract's reliability and durability. Volatile ones get a
    deep history: a replay faster than real time would otherwise overwrite samples
    a reliable subscriber has not acknowledged yet (latched ones keep depth 1)."""
    from rclpy.qos import DurabilityPolicy, QoSProfile

    from nerf_nav.nodes.recorder_node import message_class

    def replay_qos(name):
        p = _profiles()[name]
        if p.durability == DurabilityPolicy.TRANSIENT_LOCAL:
            return p
        return QoSProfile(depth=max(p.depth, 1000), reliability=p.reliability, durability=p.durability,
                          history=p.history)

    return {t.name: node.create_publisher(message_class(t.msg_type), t.name, replay_qos(t.qos)) for t in topics}


def play(args) -> int:
    import rclpy

    reader = open_reader(args.bag)
    recorded = {c.topic for c in reader.connections}
    reader.close()
    wanted = [t for t in TOPICS if t.name in recorded and (not args.topics or t.name in args.topics)]
    if args.topics:
        unknown = sorted(set(args.topics) - {t.name for t in wanted})
        if unknown:
            print(f"replay: topics not in {args.bag}: {unknown}", file=sys.stderr)
            return 2
    rclpy.init(domain_id=args.domain_id)
    node = rclpy.create_node("bag_replay")
    pubs = _publishers(node, wanted)
    names = [t.name for t in wanted]
    # Discovery takes ~0.5 s: give subscribers time to match before the first
    # (volatile) message; done early once every publisher has one.
    deadline = time.monotonic() + args.wait_s
    while time.monotonic() < deadline and not all(p.get_subscription_count() for p in pubs.values()):
        time.sleep(0.05)
    try:
        while True:
            messages = list(iter_raw(args.bag, names))
            offsets = schedule([m[2] for m in messages], None if args.max else args.rate)
            t0 = time.monotonic()
            for (topic, _type, _ts, raw), offset in zip(messages, offsets):
                delay = t0 + offset - time.monotonic()
                if delay > 0:
                    time.sleep(delay)
                pubs[topic].publish(raw)
            print(f"replay: {len(messages)} messages of {len(names)} topics in {time.monotonic() - t0:.1f} s")
            if not args.loop:
                break
        # Reliable messages still in flight die with the writer: wait for the acks.
        from rclpy.duration import Duration

        for pub in pubs.values():
            pub.wait_for_all_acked(Duration(seconds=2.0))
    except KeyboardInterrupt:
        pass
    finally:
        node.destroy_node()
        rclpy.try_shutdown()
    return 0


def rerun(args) -> int:
    import rclpy
    from geometry_msgs.msg import TwistStamped
    from rclpy.executors import SingleThreadedExecutor

    from nerf_nav.contract import topic as contract_topic
    from nerf_nav.launch.graph import PLANNING_NODES, graph_params, node_argv
    from nerf_nav.launch.processes import ProcessGroup, wait_until
    from nerf_nav.nodes import qos
    from nerf_nav.nodes.conversions import stamp_key

    info_file = args.bag / "nerf_nav_run.json"
    if not info_file.exists():
        print(f"replay: {info_file} missing: --rerun needs a bag recorded by scripts/launch.py", file=sys.stderr)
        return 2
    info = json.loads(info_file.read_text())
    if not info.get("lockstep", True):
        print("replay: --rerun compares commands only for lockstep recordings", file=sys.stderr)
        return 2
    scenario_file = scenario_path(info["scenario_file"]) if not Path(info["scenario_file"]).exists() \
        else Path(info["scenario_file"])
    map_path = args.map or Path(info["map"])
    if not map_path.exists():
        map_path = REPO_ROOT / "data" / "maps" / f"{scenario_file.stem}.nerfmap"
    if not map_path.exists():
        print(f"replay: NeRF map {map_path} missing; build it with scripts/build_map.py --scenario "
              f"{scenario_file} --out {map_path}", file=sys.stderr)
        return 2
    run = load_recorded_run(args.bag)
    if not run.frames:
        print(f"replay: no complete sensor frames in {args.bag}", file=sys.stderr)
        return 2
    domain_id = args.domain_id if args.domain_id is not None else int(os.environ.get("ROS_DOMAIN_ID", "43"))
    log_dir = args.log_dir or REPO_ROOT / "runs" / f"rerun-{args.bag.name}"
    params = graph_params(scenario_file, map_path, info["method"], True, info.get("seed"), None)
    # the recorded run's --params overrides (copied into the bag by scripts/launch.py)
    overrides = args.bag / info["params_file"] if info.get("params_file") else None
    if overrides is not None and not overrides.exists():
        print(f"replay: {overrides} missing: the run used parameter overrides the bag no longer holds",
              file=sys.stderr)
        return 2
    group = ProcessGroup(domain_id=domain_id, log_dir=log_dir)
    context = rclpy.Context()
    rclpy.init(context=context, domain_id=domain_id)
    node = rclpy.create_node("bag_rerun", context=context)
    executor = SingleThreadedExecutor(context=context)
    executor.add_node(node)
    spin = lambda t: executor.spin_once(timeout_sec=t)  # noqa: E731
    pubs = _publishers(node, [contract_topic(t) for t in
                              ("/clock", "/odom", "/stereo/left/image_rect", "/stereo/right/image_rect",
                               "/stereo/left/camera_info", "/stereo/right/camera_info", "/goal_pose")])
    answers: dict = {}
    node.create_subscription(TwistStamped, "/cmd_vel_stamped",
                             lambda m: answers.__setitem__(stamp_key(m.header.stamp),
                                                           (m.twist.linear.x, m.twist.angular.z)), qos.RELIABLE)
    from nav_msgs.msg import OccupancyGrid

    ready = []
    node.create_subscription(OccupancyGrid, "/global_costmap", lambda m: ready.append(1), qos.LATCHED)
    worst = 0.0
    compared = 0
    mismatches: list[str] = []
    try:
        for name in PLANNING_NODES:
            group.start_python(name, node_argv(name, params[name], log_dir / "params", overrides))
        wait_until(lambda: bool(ready) or (group.assert_alive() or False), 180.0, spin, "the planning nodes")
        if run.goal is not None:
            pubs["/goal_pose"].publish(run.goal)
        wait_until(lambda: pubs["/odom"].get_subscription_count() >= 3
                   and pubs["/stereo/left/image_rect"].get_subscription_count() >= 1, 30.0, spin,
                   "the planning nodes' subscriptions")
        for k, frame in enumerate(run.frames):
            # Images are best effort: a frame lost in transit is sent again (same stamp, so
            # the nodes' answer is the same) rather than waited for forever.
            deadline = time.monotonic() + args.frame_timeout_s
            while frame.stamp not in answers:
                if frame.clock is not None:
                    pubs["/clock"].publish(frame.clock)
                for topic_name in ("/odom", "/stereo/left/camera_info", "/stereo/right/camera_info",
                                   "/stereo/left/image_rect", "/stereo/right/image_rect"):
                    pubs[topic_name].publish(frame.raw[topic_name])
                resend_at = min(deadline, time.monotonic() + 10.0)
                wait_until(lambda: frame.stamp in answers or time.monotonic() > resend_at
                           or (group.assert_alive() or False), args.frame_timeout_s + 1, spin,
                           f"the command answering frame {k}")
                if frame.stamp not in answers and time.monotonic() > deadline:
                    raise TimeoutError(f"no command answering frame {k} within {args.frame_timeout_s:.0f} s")
                if frame.stamp not in answers:
                    continue
            if frame.stamp in run.commands:
                v0, w0 = run.commands[frame.stamp]
                v1, w1 = answers[frame.stamp]
                diff = max(abs(v1 - v0), abs(w1 - w0))
                if diff > args.tolerance and len(mismatches) < 5:
                    mismatches.append(f"frame {k} (t={frame.stamp[0]}.{frame.stamp[1]:09d}): recorded "
                                      f"v={v0:.3f} w={w0:.3f}, re-run v={v1:.3f} w={w1:.3f}")
                worst = max(worst, diff)
                compared += 1
    except (TimeoutError, AssertionError) as exc:
        print(f"replay: re-run failed: {exc}", file=sys.stderr)
        return 1
    finally:
        group.stop_all()
        executor.shutdown()
        node.destroy_node()
        rclpy.try_shutdown(context=context)
    ok = compared > 0 and worst <= args.tolerance
    for line in mismatches:
        print(f"replay --rerun: {line}")
    print(f"replay --rerun: {compared} frames compared, max |command difference| {worst:.2e} "
          f"(tolerance {args.tolerance:g}): {'MATCH' if ok else 'MISMATCH'}")
    return 0 if ok else 1


def main(argv=None) -> int:
    args = parse_args(argv)
    try:
        return rerun(args) if args.rerun else play(args)
    except BagError as exc:
        print(f"replay: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
