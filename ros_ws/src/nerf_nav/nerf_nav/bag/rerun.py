"""The determinism harness (`scripts/replay.py BAG --rerun`): fresh planning nodes on a
recorded run's sensors, their commands compared with the recorded ones.

Fresh stereo_costmap + costmap_updater + global_planner + arc_selector + nerf_server
(started as the launcher starts them, `nerf_nav.launch.graph`, with the run's
parameter overrides from the bag) are fed the recorded sensor frames one at a time
(lockstep) in an isolated graph; each /cmd_vel_stamped answer is compared with the
recorded command of the same stamp. Exit status 0 when every command matches within
the tolerance, 1 otherwise (or when the re-run fails), 2 when the bag cannot be
re-run (no run info, not lockstep, no map of the recorded hash, no frames).

The run info, the map check and the comparison are plain functions (no rclpy);
`rerun` imports rclpy once the inputs are known to be good.
"""
from __future__ import annotations

import json
import os
import subprocess
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path

from nerf_nav.bag.replay import load_recorded_run
from nerf_nav.paths import REPO_ROOT, recorded_scenario

#: how the bag was made (written by the launcher beside metadata.yaml)
RUN_INFO_FILE = "nerf_nav_run.json"
#: topics the harness publishes
FED_TOPICS = ("/clock", "/odom", "/stereo/left/image_rect", "/stereo/right/image_rect",
              "/stereo/left/camera_info", "/stereo/right/camera_info", "/goal_pose", "/sim/true_costmap")
#: one frame's messages, in the order they are sent
FRAME_TOPICS = ("/odom", "/stereo/left/camera_info", "/stereo/right/camera_info",
                "/stereo/left/image_rect", "/stereo/right/image_rect")
#: a lost (best-effort) frame is sent again after this long [s]
RESEND_S = 10.0
#: mismatching frames listed in the report
MAX_LISTED = 5


class RerunRefused(Exception):
    """The bag cannot be re-run (the message says why); exit status 2."""


@dataclass
class CommandComparison:
    """Recorded vs re-run (v, omega) per frame: the worst difference and the first mismatches."""

    tolerance: float
    worst: float = 0.0
    compared: int = 0
    mismatches: list[str] = field(default_factory=list)

    def add(self, k: int, stamp: tuple[int, int], recorded: tuple[float, float], rerun: tuple[float, float]) -> None:
        v0, w0 = recorded
        v1, w1 = rerun
        diff = max(abs(v1 - v0), abs(w1 - w0))
        if diff > self.tolerance and len(self.mismatches) < MAX_LISTED:
            self.mismatches.append(f"frame {k} (t={stamp[0]}.{stamp[1]:09d}): recorded "
                                   f"v={v0:.3f} w={w0:.3f}, re-run v={v1:.3f} w={w1:.3f}")
        self.worst = max(self.worst, diff)
        self.compared += 1

    @property
    def ok(self) -> bool:
        return self.compared > 0 and self.worst <= self.tolerance

    def report(self) -> list[str]:
        lines = [f"replay --rerun: {line}" for line in self.mismatches]
        lines.append(f"replay --rerun: {self.compared} frames compared, max |command difference| {self.worst:.2e} "
                     f"(tolerance {self.tolerance:g}): {'MATCH' if self.ok else 'MISMATCH'}")
        return lines


def load_run_info(bag: Path) -> dict:
    """The bag's nerf_nav_run.json; RerunRefused when missing or not a lockstep run."""
    info_file = bag / RUN_INFO_FILE
    if not info_file.exists():
        raise RerunRefused(f"{info_file} missing: --rerun needs a bag recorded by scripts/launch.py")
    info = json.loads(info_file.read_text())
    if not info.get("lockstep", True):
        raise RerunRefused("--rerun compares commands only for lockstep recordings")
    return info


def run_scenario_file(info: dict) -> Path:
    """The recorded scenario file, else the scenario of that name in this checkout."""
    return recorded_scenario(info["scenario_file"])


def candidate_map(info: dict, map_arg: Path | None, scenario_file: Path) -> Path:
    """--map, else the recorded map path, else data/maps/<scenario>.nerfmap."""
    map_path = map_arg or Path(info["map"])
    if not map_path.exists():
        map_path = REPO_ROOT / "data" / "maps" / f"{scenario_file.stem}.nerfmap"
    return map_path


def overrides_file(bag: Path, info: dict) -> Path | None:
    """The recorded run's --params overrides (copied into the bag by the launcher)."""
    overrides = bag / info["params_file"] if info.get("params_file") else None
    if overrides is not None and not overrides.exists():
        raise RerunRefused(f"{overrides} missing: the run used parameter overrides the bag no longer holds")
    return overrides


def recorded_map(info: dict, map_path: Path, scenario_file: Path) -> Path | None:
    """The map file the recording was made with: checked by hash, rebuilt from its recipe if missing."""
    from nerf_nav.bag.map_identity import MapMismatchError, build_command, check, map_identity

    wanted = info.get("map_hash")
    have = map_identity(map_path)["map_hash"] if map_path.exists() else None
    if wanted and have != wanted and info.get("map_build"):
        # keep the user's map; the recorded one is built beside it, named by its hash
        built = map_path.with_name(f"{scenario_file.stem}_{wanted}.nerfmap")
        if not built.exists():
            cmd = build_command(info["map_build"], scenario_file, built, sys.executable,
                                REPO_ROOT / "scripts" / "build_map.py")
            print(f"replay: rebuilding the recorded map {wanted}: {' '.join(cmd)}", flush=True)
            if subprocess.run(cmd).returncode != 0 or not built.exists():
                print("replay: rebuilding the recorded map failed", file=sys.stderr)
                return None
        map_path, have = built, map_identity(built)["map_hash"]
    if not map_path.exists():
        print(f"replay: NeRF map {map_path} missing; build it with scripts/build_map.py --scenario "
              f"{scenario_file} --out {map_path}", file=sys.stderr)
        return None
    try:
        check(wanted, have, map_path)
    except MapMismatchError as exc:
        print(f"replay: --rerun refused: {exc}", file=sys.stderr)
        return None
    if wanted:
        print(f"replay: NeRF map {map_path} is the recorded map {wanted}", flush=True)
    return map_path


def replay_publishers(node, topics):
    """Publishers of `topics` (TopicSpecs) with their replay QoS (`nodes.qos.replay_qos`)."""
    from nerf_nav.nodes.qos import replay_qos
    from nerf_nav.nodes.recorder_node import message_class

    return {t.name: node.create_publisher(message_class(t.msg_type), t.name, replay_qos(t.qos)) for t in topics}


def rerun(bag: Path, *, map_arg: Path | None = None, tolerance: float = 1e-3, frame_timeout_s: float = 60.0,
          domain_id: int | None = None, log_dir: Path | None = None) -> int:
    """Re-run the planning nodes on the bag's recorded sensors; the exit status (module doc)."""
    from nerf_nav.launch.graph import PLANNING_NODES, graph_params

    bag = Path(bag)
    try:
        info = load_run_info(bag)
    except RerunRefused as exc:
        print(f"replay: {exc}", file=sys.stderr)
        return 2
    scenario_file = run_scenario_file(info)
    map_path = recorded_map(info, candidate_map(info, map_arg, scenario_file), scenario_file)
    if map_path is None:
        return 2
    run = load_recorded_run(bag)
    if not run.frames:
        print(f"replay: no complete sensor frames in {bag}", file=sys.stderr)
        return 2
    if run.lost_frames():
        first = run.frames[0].stamp
        print(f"replay: {bag} holds {len(run.frames)} complete sensor frames of the {run.frames_published} the "
              f"run published (first at t={first[0]}.{first[1]:09d}): a re-run would start from another "
              "state than the recording's, so its commands cannot be compared", file=sys.stderr)
        return 2
    domain_id = domain_id if domain_id is not None else int(os.environ.get("ROS_DOMAIN_ID", "43"))
    log_dir = log_dir or REPO_ROOT / "runs" / f"rerun-{bag.name}"
    params = graph_params(scenario_file, map_path, info["method"], True, info.get("seed"), None, PLANNING_NODES)
    # The re-run waits for every answer itself (frame_timeout_s, sending lost frames again): the
    # arc selector's wall-clock fallback (plan_wait_s) must not answer a frame that is only slow
    # (a loaded host) with stale inputs first, which would read as a mismatch.
    params["arc_selector"]["plan_wait_s"] = max(30.0, 2.0 * float(frame_timeout_s))
    try:
        overrides = overrides_file(bag, info)
    except RerunRefused as exc:
        print(f"replay: {exc}", file=sys.stderr)
        return 2
    comparison = CommandComparison(tolerance)
    try:
        _feed_and_compare(run, PLANNING_NODES, params, overrides, domain_id, log_dir, frame_timeout_s, comparison)
    except (TimeoutError, AssertionError) as exc:
        print(f"replay: re-run failed: {exc}", file=sys.stderr)
        return 1
    for line in comparison.report():
        print(line)
    return 0 if comparison.ok else 1


def _feed_and_compare(run, node_names, params, overrides, domain_id, log_dir, frame_timeout_s,
                      comparison: CommandComparison) -> None:
    import rclpy
    from geometry_msgs.msg import TwistStamped
    from nav_msgs.msg import OccupancyGrid
    from rclpy.executors import SingleThreadedExecutor

    from nerf_nav.contract import topic as contract_topic
    from nerf_nav.launch.graph import node_argv
    from nerf_nav.launch.processes import ProcessGroup, wait_until
    from nerf_nav.nodes import qos
    from nerf_nav.nodes.conversions import stamp_key

    group = ProcessGroup(domain_id=domain_id, log_dir=log_dir)
    context = rclpy.Context()
    rclpy.init(context=context, domain_id=domain_id)
    node = rclpy.create_node("bag_rerun", context=context)
    executor = SingleThreadedExecutor(context=context)
    executor.add_node(node)
    spin = lambda t: executor.spin_once(timeout_sec=t)  # noqa: E731
    pubs = replay_publishers(node, [contract_topic(t) for t in FED_TOPICS])
    answers: dict = {}
    node.create_subscription(TwistStamped, "/cmd_vel_stamped",
                             lambda m: answers.__setitem__(stamp_key(m.header.stamp),
                                                           (m.twist.linear.x, m.twist.angular.z)), qos.RELIABLE)
    ready = []
    node.create_subscription(OccupancyGrid, "/global_costmap", lambda m: ready.append(1), qos.LATCHED)
    try:
        if run.true_costmap is not None:  # latched: the oracle updater waits for it before its prior
            pubs["/sim/true_costmap"].publish(run.true_costmap)
        for name in node_names:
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
            deadline = time.monotonic() + frame_timeout_s
            while frame.stamp not in answers:
                if frame.clock is not None:
                    pubs["/clock"].publish(frame.clock)
                for topic_name in FRAME_TOPICS:
                    pubs[topic_name].publish(frame.raw[topic_name])
                resend_at = min(deadline, time.monotonic() + RESEND_S)
                wait_until(lambda: frame.stamp in answers or time.monotonic() > resend_at
                           or (group.assert_alive() or False), frame_timeout_s + 1, spin,
                           f"the command answering frame {k}")
                if frame.stamp not in answers and time.monotonic() > deadline:
                    raise TimeoutError(f"no command answering frame {k} within {frame_timeout_s:.0f} s")
                if frame.stamp not in answers:
                    continue
            if frame.stamp in run.commands:
                comparison.add(k, frame.stamp, run.commands[frame.stamp], answers[frame.stamp])
    finally:
        group.stop_all()
        executor.shutdown()
        node.destroy_node()
        rclpy.try_shutdown(context=context)
