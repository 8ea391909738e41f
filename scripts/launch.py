#!/usr/bin/env python3
"""Start the whole nerf-nav graph, run one mission, record it, summarise it.

  scripts/launch.py --scenario small_rocks.yaml [--method krr_nerf] [--map FILE]
                    [--params FILE] [--record DIR | --no-record] [--lockstep | --realtime]
                    [--domain-id N] [--timeout-s S] [--seed N] [--respawn] [--run-dir DIR]

Each node runs as its own process (logs in the run directory). The launcher waits
until every node is up, the NeRF services answer and the first global costmap is
out, then publishes /goal_pose from the scenario; it follows /rover/status and
ends with a summary line and <run-dir>/summary.json. Ctrl-C or a crashed node
ends everything cleanly (children stopped by pid, bag closed); exit status 0 for
a completed mission (reached, stuck or timeout), 2 if a node crashed (the NeRF
server's death after start-up is reported but the run goes on), 3 if the
graph never became ready, 130 on Ctrl-C.
"""
from __future__ import annotations

import argparse
import json
import os
import shutil
import subprocess
import sys
import time
from datetime import datetime
from pathlib import Path

from nerf_nav.launch.processes import ProcessGroup
from nerf_nav.launch.graph import ALL_NODES, graph_params, node_argv
from nerf_nav.paths import REPO_ROOT, scenario_path

#: the --params override file, copied into a recorded bag (read by replay.py --rerun)
RUN_PARAMS_FILE = "nerf_nav_params.yaml"

METHODS = ("krr_nerf", "none", "naive", "krr_position", "oracle")
# Nodes whose death after start-up does not end the run: the updater holds the
# NeRF features it needs in memory, so the mission goes on "on the last map".
NON_CRITICAL = ("nerf_server",)


def parse_args(argv=None) -> argparse.Namespace:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--scenario", default="tiny.yaml", help="scenario YAML (path or name in config/scenarios)")
    ap.add_argument("--method", choices=METHODS, default="krr_nerf", help="global costmap update method")
    ap.add_argument("--map", type=Path, help="NeRF map file (default data/maps/<scenario>.nerfmap; built if missing)")
    ap.add_argument("--map-preset", default=None, help="build_map.py preset when the map is built (default: "
                    "'tiny' for the tiny scenario, else 'default')")
    ap.add_argument("--params", type=Path, help="extra ROS 2 parameter YAML applied to every node (overrides)")
    rec = ap.add_mutually_exclusive_group()
    rec.add_argument("--record", type=Path, help="bag directory to create (default bags/<run-name>)")
    rec.add_argument("--no-record", action="store_true", help="do not record a bag")
    mode = ap.add_mutually_exclusive_group()
    mode.add_argument("--lockstep", dest="lockstep", action="store_true", default=True,
                      help="sim waits for the command answering each frame (default; deterministic)")
    mode.add_argument("--realtime", dest="lockstep", action="store_false", help="sim advances with the wall clock")
    ap.add_argument("--domain-id", type=int, default=None, help="ROS_DOMAIN_ID (default: from env, else 42)")
    ap.add_argument("--timeout-s", type=float, default=900.0, help="wall-clock limit of the mission [s]")
    ap.add_argument("--startup-timeout-s", type=float, default=180.0, help="wall-clock limit for the graph to be up")
    ap.add_argument("--seed", type=int, default=None, help="scenario seed override (rock placement, noise)")
    ap.add_argument("--respawn", action="store_true", help="restart nodes that crash instead of ending the run")
    ap.add_argument("--run-dir", type=Path, help="logs + summary.json (default runs/<run-name>)")
    ap.add_argument("--quiet", action="store_true", help="no progress lines")
    return ap.parse_args(argv)


def ensure_map(args, scenario_file: Path, scenario_name: str) -> Path:
    map_path = args.map or REPO_ROOT / "data" / "maps" / f"{scenario_name}.nerfmap"
    if map_path.exists():
        return map_path
    preset = args.map_preset or ("tiny" if scenario_name == "tiny" else "default")
    print(f"[launch] map {map_path} missing: building it (preset {preset}) ...", flush=True)
    cmd = [sys.executable, str(REPO_ROOT / "scripts" / "build_map.py"), "--scenario", str(scenario_file),
           "--out", str(map_path), "--preset", preset]
    if subprocess.run(cmd).returncode != 0 or not map_path.exists():
        raise SystemExit(f"[launch] building the map failed: {' '.join(cmd)}")
    return map_path


def main(argv=None) -> int:
    args = parse_args(argv)
    scenario_file = scenario_path(args.scenario)
    if not scenario_file.exists():
        print(f"[launch] scenario {args.scenario} not found ({scenario_file})", file=sys.stderr)
        return 1
    from nerf_nav.sim.scenario import load_scenario

    scenario = load_scenario(scenario_file, seed=args.seed)
    map_path = ensure_map(args, scenario_file, scenario_file.stem)
    run_name = f"{datetime.now():%Y%m%d-%H%M%S}-{scenario_file.stem}-{args.method}" + (
        f"-s{args.seed}" if args.seed is not None else "")
    run_dir = args.run_dir or REPO_ROOT / "runs" / run_name
    run_dir.mkdir(parents=True, exist_ok=True)
    bag_path = None if args.no_record else (args.record or REPO_ROOT / "bags" / run_name)
    domain_id = args.domain_id if args.domain_id is not None else int(os.environ.get("ROS_DOMAIN_ID", "42"))

    per_node = graph_params(scenario_file, map_path, args.method, args.lockstep, args.seed, bag_path)
    names = [n for n in ALL_NODES if not (n == "recorder" and bag_path is None)]
    group = ProcessGroup(domain_id=domain_id, log_dir=run_dir / "logs")
    print(f"[launch] run {run_name}: scenario {scenario.name}, method {args.method}, domain {domain_id}, "
          f"{'lockstep' if args.lockstep else 'real time'}; logs in {run_dir}", flush=True)

    import rclpy
    from rclpy.executors import SingleThreadedExecutor

    from nerf_nav.launch.monitor import RunMonitor

    context = rclpy.Context()
    rclpy.init(context=context, domain_id=domain_id)
    monitor = RunMonitor(goal_xy=(scenario.goal[0], scenario.goal[1]), context=context)
    executor = SingleThreadedExecutor(context=context)
    executor.add_node(monitor)
    status = 0
    outcome = None
    failed: list[str] = []  # non-critical nodes that died
    try:
        for name in names:
            group.start_python(name, node_argv(name, per_node[name], run_dir / "params", args.params))
        # 1) the graph comes up
        deadline = time.monotonic() + args.startup_timeout_s
        lacking = monitor.missing(names)
        while lacking:
            executor.spin_once(timeout_sec=0.1)
            crashed = group.dead()
            if crashed:
                raise ChildCrashed(crashed[0])
            if time.monotonic() > deadline:
                print(f"[launch] graph not ready after {args.startup_timeout_s:.0f} s; missing: {lacking}",
                      file=sys.stderr)
                outcome, status = "not_ready", 3
                break
            lacking = monitor.missing(names)
        # 2) the mission
        if outcome is None:
            print("[launch] graph ready: sending the goal", flush=True)
            monitor.send_goal()
            mission_deadline = time.monotonic() + args.timeout_s
            last_print = 0.0
            while not monitor.finished:
                executor.spin_once(timeout_sec=0.1)
                for child in group.dead():
                    if child.name in failed:
                        continue
                    if args.respawn and child.name != "recorder":
                        print(f"[launch] {child.name} died (exit {child.proc.returncode}); respawning", flush=True)
                        group.restart(child)
                    elif child.name in NON_CRITICAL:
                        failed.append(child.name)
                        print(f"[launch] {child.name} died (exit {child.proc.returncode}) at t={monitor.result.time_s:.1f} s;"
                              f" the run continues on the last map; last log lines:\n{child.log_tail(10)}", flush=True)
                    else:
                        raise ChildCrashed(child)
                if time.monotonic() > mission_deadline:
                    outcome = "timeout"
                    monitor.result.message = f"wall-clock limit {args.timeout_s:.0f} s reached"
                    break
                if not args.quiet and time.monotonic() - last_print > 2.0:
                    print(f"[launch] {monitor.progress_line()}", flush=True)
                    last_print = time.monotonic()
    except ChildCrashed as crash:
        child = crash.child
        print(f"[launch] node {child.name} crashed (exit {child.proc.returncode}); last log lines:\n"
              f"{child.log_tail(20)}", file=sys.stderr)
        outcome, status = "crashed", 2
        monitor.result.message = f"{child.name} crashed"
    except KeyboardInterrupt:
        print("\n[launch] interrupted: stopping the graph", file=sys.stderr)
        outcome, status = "interrupted", 130
    finally:
        codes = group.stop_all(grace_s=8.0)
        result = monitor.finalize(outcome)
        if failed:
            result.message = (result.message + "; " if result.message else "") + f"died during the run: {failed}"
            status = status or 2
        executor.shutdown()
        monitor.destroy_node()
        rclpy.try_shutdown(context=context)
    summary = {"run": run_name, "scenario": scenario.name, "scenario_file": str(scenario_file),
               "method": args.method, "seed": args.seed, "lockstep": args.lockstep, "map": str(map_path),
               "bag": str(bag_path) if bag_path else None, "exit_codes": codes, "node_failures": failed,
               **result.as_dict()}
    (run_dir / "summary.json").write_text(json.dumps(summary, indent=1))
    if bag_path is not None and (bag_path / "metadata.yaml").exists():
        # How the bag was made, for `replay.py --rerun` (rosbag2 ignores extra files).
        run_info = {k: summary[k] for k in ("scenario_file", "method", "seed", "lockstep", "map")}
        if args.params is not None:  # the run's parameter overrides travel with the bag
            shutil.copyfile(args.params, bag_path / RUN_PARAMS_FILE)
            run_info["params_file"] = RUN_PARAMS_FILE
        (bag_path / "nerf_nav_run.json").write_text(json.dumps(run_info, indent=1))
    print(f"[launch] {result.outcome.upper()}: time {result.time_s:.1f} s, distance {result.distance_m:.1f} m, "
          f"true cost {result.true_cost:.2f}, perceived cost {result.perceived_cost:.2f}, "
          f"collisions {result.collisions}, replans {result.replans}, cycle p95 {result.cycle_p95_ms:.0f} ms "
          f"-> {run_dir / 'summary.json'}", flush=True)
    return status


class ChildCrashed(Exception):
    def __init__(self, child):
        super().__init__(child.name)
        self.child = child


if __name__ == "__main__":
    sys.exit(main())
