#!/usr/bin/env python3
"""Start the whole nerf-nav graph, run one mission, record it, summarise it.

  scripts/launch.py --scenario small_rocks.yaml [--method krr_nerf] [--map FILE]
                    [--params FILE] [--record DIR | --no-record] [--lockstep | --realtime]
                    [--domain-id N] [--timeout-s S] [--seed N] [--respawn] [--run-dir DIR]

Each node runs as its own process (logs in the run directory). The launcher waits
until every node is up, the NeRF services answer and the first global costmap is
out, then publishes /goal_pose from the scenario; it follows /rover/status and
ends with a summary line and <run-dir>/summary.json. Ctrl-C or a crashed node
ends everything cleanly (children stopped by pid, the recorder last, bag closed);
exit status 0 for a completed mission (reached, stuck or timeout) in which every
node exited 0, 2 if a node crashed or exited non-zero at shutdown (listed in
summary.json's node_failures and exit_failures; the NeRF server's death after
start-up is reported but the run goes on), 3 if the graph never became ready,
4 if sim_node rejected the goal (outcome rejected_goal: not finite or outside
the map), 130 on Ctrl-C or SIGTERM.
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

from nerf_nav.launch.mission import run_mission
from nerf_nav.planning.global_costmap import METHODS  # the updater's methods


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


def main(argv=None) -> int:
    return run_mission(parse_args(argv))


if __name__ == "__main__":
    sys.exit(main())
