"""One mission of the whole graph: start, wait until ready, follow, stop, summarise.

scripts/launch.py is argparse over `run_mission`. The policies are plain functions
over duck-typed parts (a monitor with `missing`/`finished`/`result`, a process group
with `dead`/`restart`, a spin callable, a clock), so they are unit-tested without a
ROS graph; only `run_mission` imports rclpy (lazily).

* readiness (`wait_ready`): every node is up (monitor.missing) before the startup
  timeout, else outcome not_ready (exit 3); a child that dies meanwhile is a crash;
* during the mission (`follow_mission`, `death_action`): a dead child is respawned
  with --respawn (never the recorder); a NON_CRITICAL node's death is reported and
  the run goes on; any other death is a crash (exit 2); the wall-clock limit ends the
  run as outcome timeout;
* at the end (`account_failures`): rejected goal -> 4, a non-critical node that died
  or a node that did not exit 0 when stopped -> 2 (the first status set wins), except a
  node whose log shows it hung in its DDS teardown with its messages delivered
  (`teardown_hangs`, named in the summary);
* `build_summary` / `write_summary` / `write_run_info`: <run-dir>/summary.json and,
  beside a recorded bag, nerf_nav_run.json (+ the --params file) for `replay.py --rerun`;
  written before the ROS teardown, which `bounded_teardown` limits in time (a DDS
  teardown that hangs ends the process with exit 1; the summary is kept).
"""
from __future__ import annotations

import faulthandler
import json
import os
import shutil
import signal
import sys
import time
from dataclasses import dataclass
from datetime import datetime
from pathlib import Path

from nerf_nav.errors import NerfNavError
from nerf_nav.launch import maps
from nerf_nav.launch.graph import graph_params, mission_nodes, node_argv, param_files
from nerf_nav.launch.processes import ProcessGroup, failed_exits
from nerf_nav.nodes.shutdown import LAUNCHER_GRACE_S, stream_with_fd, teardown_hung
from nerf_nav.paths import REPO_ROOT, scenario_path

#: the --params override file, copied into a recorded bag (read by replay.py --rerun)
RUN_PARAMS_FILE = "nerf_nav_params.yaml"
#: how the bag was made (beside its metadata.yaml; rosbag2 ignores extra files)
RUN_INFO_FILE = "nerf_nav_run.json"
#: Nodes whose death after start-up does not end the run: the updater holds the
#: NeRF features it needs in memory, so the mission goes on "on the last map".
NON_CRITICAL = ("nerf_server",)

#: exit statuses of a mission
EXIT_OK = 0
EXIT_NO_SCENARIO = 1
EXIT_NODE_FAILED = 2
EXIT_NOT_READY = 3
EXIT_REJECTED_GOAL = 4
EXIT_INTERRUPTED = 130
#: The ROS teardown (executor, monitor node, context) is abandoned after this long [s] (bounded_teardown).
TEARDOWN_TIMEOUT_S = 30.0

#: summary.json keys of bag provenance copied into nerf_nav_run.json
RUN_INFO_KEYS = ("scenario_file", "method", "seed", "lockstep", "map", "map_hash")


class ChildCrashed(Exception):
    def __init__(self, child):
        super().__init__(child.name)
        self.child = child


def make_run_name(now: datetime, scenario_stem: str, method: str, seed: int | None) -> str:
    return f"{now:%Y%m%d-%H%M%S}-{scenario_stem}-{method}" + (f"-s{seed}" if seed is not None else "")


def resolve_domain_id(domain_id: int | None, default: str = "42") -> int:
    return domain_id if domain_id is not None else int(os.environ.get("ROS_DOMAIN_ID", default))


def launch_nodes(bag_path: Path | None) -> list[str]:
    """The graph's nodes in start order (no recorder without a bag)."""
    return list(mission_nodes(bag_path))


def ensure_map(map_arg: Path | None, map_preset: str | None, scenario_file: Path, scenario_name: str) -> Path:
    """The run's map: --map or data/maps/<scenario>.nerfmap, built (inheriting stdout) if missing."""
    map_path = map_arg or maps.default_map_path(scenario_name)
    if map_path.exists():
        return map_path
    preset = map_preset or maps.default_preset(scenario_name)
    print(f"[launch] map {map_path} missing: building it (preset {preset}) ...", flush=True)
    cmd = maps.build_map_command(scenario_file, map_path, preset)
    try:
        maps.ensure_map(map_path, cmd)
    except maps.MapBuildError:
        raise SystemExit(f"[launch] building the map failed: {' '.join(cmd)}") from None
    return map_path


def death_action(name: str, respawn: bool, failed: list[str]) -> str:
    """What to do about child `name` found dead during the mission:
    'ignore' (a non-critical node already reported), 'respawn', 'continue' (report it,
    the run goes on) or 'crash' (end the run)."""
    if name in failed:
        return "ignore"
    if respawn and name != "recorder":
        return "respawn"
    if name in NON_CRITICAL:
        return "continue"
    return "crash"


def wait_ready(monitor, group, names, timeout_s: float, spin, check_stop, clock=time.monotonic) -> bool:
    """Spin until monitor.missing(names) is empty: True; False after timeout_s (printed).
    ChildCrashed when a child dies meanwhile."""
    deadline = clock() + timeout_s
    lacking = monitor.missing(names)
    while lacking:
        spin(0.1)
        check_stop()
        crashed = group.dead()
        if crashed:
            raise ChildCrashed(crashed[0])
        if clock() > deadline:
            print(f"[launch] graph not ready after {timeout_s:.0f} s; missing: {lacking}", file=sys.stderr)
            return False
        lacking = monitor.missing(names)
    return True


def follow_mission(monitor, group, failed: list[str], *, respawn: bool, timeout_s: float, quiet: bool, spin,
                   check_stop, clock=time.monotonic) -> str | None:
    """Send the goal and spin until the monitor has the run's end; returns 'timeout' when
    the wall-clock limit ended it first, else None. Non-critical nodes that die are
    appended to `failed`; ChildCrashed for a critical one (policy: `death_action`)."""
    print("[launch] graph ready: sending the goal", flush=True)
    monitor.send_goal()
    mission_deadline = clock() + timeout_s
    last_print = 0.0
    while not monitor.finished:
        spin(0.1)
        check_stop()
        for child in group.dead():
            action = death_action(child.name, respawn, failed)
            if action == "ignore":
                continue
            if action == "respawn":
                print(f"[launch] {child.name} died (exit {child.proc.returncode}); respawning", flush=True)
                group.restart(child)
            elif action == "continue":
                failed.append(child.name)
                print(f"[launch] {child.name} died (exit {child.proc.returncode}) at t={monitor.result.time_s:.1f} s;"
                      f" the run continues on the last map; last log lines:\n{child.log_tail(10)}", flush=True)
            else:
                raise ChildCrashed(child)
        if clock() > mission_deadline:
            monitor.result.message = f"wall-clock limit {timeout_s:.0f} s reached"
            return "timeout"
        if not quiet and clock() - last_print > 2.0:
            print(f"[launch] {monitor.progress_line()}", flush=True)
            last_print = clock()
    return None


def _append(message: str, text: str) -> str:
    return (message + "; " if message else "") + text


def teardown_hangs(group, codes: dict) -> list[str]:
    """The stopped nodes that hung in their middleware teardown after everything before it went
    well (`shutdown.teardown_hung` on their logs and exit codes): abandoned by their own watchdog
    (exit 0), ended by faulthandler's backstop (1) or killed by the launcher (-9), every message
    of the run acknowledged."""
    hung = []
    try:
        children = list(group.children)
    except Exception as exc:  # noqa: BLE001 - a check of the logs, not the run: never raises
        print(f"[launch] teardown check skipped: {type(exc).__name__}: {exc}", file=sys.stderr)
        return hung
    for child in children:
        if child.name not in codes:
            continue
        try:
            text = child.log_path.read_text(errors="replace")
        except OSError:
            continue
        if teardown_hung(child.name, text, codes[child.name]):
            hung.append(child.name)
    return hung


def account_failures(result, status: int, failed: list[str], codes: dict,
                     hung: list[str] = ()) -> tuple[int, dict]:
    """The final exit status and {name: exit code} of the nodes that did not exit 0.

    A rejected goal is 4; a non-critical node that died during the run, or a node with a
    non-zero exit when the graph was stopped, is 2 (added to `failed` and named in
    result.message); a status already set (crash, not ready, interrupt) stays. A node in
    `hung` (`teardown_hangs`: stuck in its DDS teardown, its messages delivered) is not a
    failure: its exit code stays in `codes`, its name in the summary's teardown_hangs."""
    if result.outcome == "rejected_goal":
        status = status or EXIT_REJECTED_GOAL
    if failed:
        result.message = _append(result.message, f"died during the run: {failed}")
        status = status or EXIT_NODE_FAILED
    exit_failures = {name: code for name, code in failed_exits(codes).items() if name not in hung}
    late = [name for name in exit_failures if name not in failed]
    if late:  # a node that did not exit 0 when stopped is a failure too
        failed += late
        result.message = _append(result.message,
                                 f"non-zero exit: {', '.join(f'{n}={exit_failures[n]}' for n in late)}")
        status = status or EXIT_NODE_FAILED
    return status, exit_failures


def map_identity_or_unknown(map_path: Path) -> dict:
    """Which map this run used: its hash, training seed and build config (None if unknown)."""
    from nerf_nav.bag.map_identity import map_identity

    try:
        return map_identity(map_path)
    except NerfNavError as exc:
        print(f"[launch] map identity unknown: {exc}", file=sys.stderr)
        return {"map_hash": None, "train_seed": None, "build": None}


def build_summary(*, run_name: str, scenario_name: str, scenario_file: Path, method: str, seed: int | None,
                  lockstep: bool, map_path: Path, ident: dict, bag_path: Path | None, codes: dict,
                  exit_failures: dict, failed: list[str], result: dict,
                  node_cpu_s: dict[str, float] | None = None, teardown_hangs: list[str] = ()) -> dict:
    """The content of summary.json (`result`: RunResult.as_dict(); `node_cpu_s`: CPU seconds per
    process at the mission's end, before the children were stopped, the launcher as 'launch')."""
    return {"run": run_name, "scenario": scenario_name, "scenario_file": str(scenario_file),
            "method": method, "seed": seed, "lockstep": lockstep, "map": str(map_path),
            "map_hash": ident["map_hash"], "map_train_seed": ident["train_seed"], "map_build": ident["build"],
            "bag": str(bag_path) if bag_path else None, "exit_codes": codes, "exit_failures": exit_failures,
            "teardown_hangs": list(teardown_hangs), "node_failures": failed, "node_cpu_s": node_cpu_s or {},
            **result}


def write_summary(run_dir: Path, summary: dict) -> Path:
    path = run_dir / "summary.json"
    path.write_text(json.dumps(summary, indent=1))
    return path


def write_run_info(bag_path: Path | None, summary: dict, ident: dict, preset: str,
                   params: Path | None) -> Path | None:
    """How the bag was made, for `replay.py --rerun` (only beside a closed bag)."""
    if bag_path is None or not (bag_path / "metadata.yaml").exists():
        return None
    run_info = {k: summary[k] for k in RUN_INFO_KEYS}
    train = (ident["build"] or {}).get("train_config", {})
    if ident["map_hash"]:  # the recipe replay.py --rerun rebuilds a missing map from (deterministic builds)
        run_info["map_build"] = {"preset": preset, "train_seed": ident["train_seed"], "threads": train.get("threads")}
    if params is not None:  # the run's parameter overrides travel with the bag
        shutil.copyfile(params, bag_path / RUN_PARAMS_FILE)
        run_info["params_file"] = RUN_PARAMS_FILE
    path = bag_path / RUN_INFO_FILE
    path.write_text(json.dumps(run_info, indent=1))
    return path


def summary_line(result, summary_path: Path) -> str:
    return (f"[launch] {result.outcome.upper()}: time {result.time_s:.1f} s, distance {result.distance_m:.1f} m, "
            f"true cost {result.true_cost:.2f}, perceived cost {result.perceived_cost:.2f}, "
            f"collisions {result.collisions} ({result.field_collisions} in rock fields), replans {result.replans}, cycle p95 {result.cycle_p95_ms:.0f} ms "
            f"-> {summary_path}")


class StopFlag:
    """SIGINT/SIGTERM handler that only notes the signal; `check` raises KeyboardInterrupt
    at the loops' next turn. A second signal raises at once."""

    def __init__(self):
        self.signals: list[int] = []

    def __bool__(self) -> bool:
        return bool(self.signals)

    def handler(self, signum, _frame):
        if self.signals:
            raise KeyboardInterrupt
        self.signals.append(signum)

    def check(self) -> None:
        if self.signals:
            raise KeyboardInterrupt

    def install(self) -> None:
        for sig in (signal.SIGINT, signal.SIGTERM):
            signal.signal(sig, self.handler)

    @staticmethod
    def ignore() -> None:
        for sig in (signal.SIGINT, signal.SIGTERM):
            signal.signal(sig, signal.SIG_IGN)


class ScenarioNotFound(NerfNavError):
    """The scenario named is neither a file nor a scenario of config/scenarios."""


@dataclass
class RunSetup:
    """Everything a mission's nodes are started from (shared by scripts/launch.py and
    the ROS 2 launch file, so both start the same nodes with the same parameters)."""

    scenario_file: Path
    scenario: object  #: nerf_nav.sim.scenario.Scenario
    map_path: Path
    run_name: str
    run_dir: Path
    bag_path: Path | None
    per_node: dict[str, dict]  #: the run's own parameters of each node (graph_params)
    names: list[str]  #: the nodes to start, in start order


def prepare_run(*, scenario: str, method: str, seed: int | None, lockstep: bool, map_arg: Path | None,
                map_preset: str | None, run_dir: Path | None, record: Path | None, no_record: bool) -> RunSetup:
    """Resolve the scenario, ensure the map, name the run, make its directory (ScenarioNotFound)."""
    scenario_file = scenario_path(scenario)
    if not scenario_file.exists():
        raise ScenarioNotFound(f"scenario {scenario} not found ({scenario_file})")
    from nerf_nav.sim.scenario import load_scenario

    loaded = load_scenario(scenario_file, seed=seed)
    map_path = ensure_map(map_arg, map_preset, scenario_file, scenario_file.stem)
    run_name = make_run_name(datetime.now(), scenario_file.stem, method, seed)
    run_dir = run_dir or REPO_ROOT / "runs" / run_name
    run_dir.mkdir(parents=True, exist_ok=True)
    bag_path = None if no_record else (record or REPO_ROOT / "bags" / run_name)
    per_node = graph_params(scenario_file, map_path, method, lockstep, seed, bag_path)
    return RunSetup(scenario_file, loaded, map_path, run_name, run_dir, bag_path, per_node, launch_nodes(bag_path))


def node_param_files(setup: RunSetup, params: Path | None) -> dict[str, list[Path]]:
    """{node: its parameter files} of a run (graph.param_files: rover.yaml, config/<node>.yaml,
    the --params overrides, the run's own file under <run-dir>/params)."""
    return {name: param_files(name, setup.per_node[name], setup.run_dir / "params", params) for name in setup.names}


def _stderr_with_fd():
    """sys.stderr if it has a file descriptor (faulthandler writes to one), else the process's own
    stderr (sys.__stderr__), e.g. under a test runner that captures sys.stderr in memory."""
    stream = stream_with_fd()
    if stream is None:
        raise NerfNavError("no stderr with a file descriptor for the teardown watchdog")
    return stream


def bounded_teardown(steps, timeout_s: float = TEARDOWN_TIMEOUT_S) -> None:
    """Call each of `steps` in turn; if they have not all returned after timeout_s, end the process (exit 1).

    Fast DDS 2.14 can deadlock while rclpy destroys a publisher at shutdown (seen once in
    80 lockstep runs: the launcher's main thread waited forever inside ~DataWriterImpl with
    its children already stopped). The call holds the GIL, so no Python thread can time it
    out; faulthandler's watchdog is a C thread that dumps every thread's traceback to
    stderr and calls _exit(1). run_mission calls this after the summary is written, so a
    hung teardown costs the run nothing but the exit status.
    """
    faulthandler.dump_traceback_later(timeout_s, exit=True, file=_stderr_with_fd())
    try:
        for step in steps:
            step()
    finally:
        faulthandler.cancel_dump_traceback_later()


def run_mission(args) -> int:
    """One mission with the options of scripts/launch.py (an argparse namespace); the exit status."""
    try:
        setup = prepare_run(scenario=args.scenario, method=args.method, seed=args.seed, lockstep=args.lockstep,
                            map_arg=args.map, map_preset=args.map_preset, run_dir=args.run_dir,
                            record=args.record, no_record=args.no_record)
    except ScenarioNotFound as exc:
        print(f"[launch] {exc}", file=sys.stderr)
        return EXIT_NO_SCENARIO
    scenario_file, scenario, map_path = setup.scenario_file, setup.scenario, setup.map_path
    run_name, run_dir, bag_path, per_node, names = (setup.run_name, setup.run_dir, setup.bag_path, setup.per_node,
                                                    setup.names)
    domain_id = resolve_domain_id(args.domain_id)
    group = ProcessGroup(domain_id=domain_id, log_dir=run_dir / "logs")
    print(f"[launch] run {run_name}: scenario {scenario.name}, method {args.method}, domain {domain_id}, "
          f"{'lockstep' if args.lockstep else 'real time'}; logs in {run_dir}", flush=True)

    import rclpy
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.signals import SignalHandlerOptions

    from nerf_nav.launch.monitor import RunMonitor

    context = rclpy.Context()
    # Ctrl-C and SIGTERM (e.g. from a job runner) both end the run cleanly: children stopped
    # by pid, the recorder last, summary written (rclpy's own handlers would shut the
    # context down under the monitor instead).
    # The handler only notes the signal; the loops stop at their next turn (a
    # KeyboardInterrupt raised inside rclpy's C++ while it converts a message would surface
    # as a RuntimeError instead). A second signal stops at once.
    stop = StopFlag()
    stop.install()
    rclpy.init(context=context, domain_id=domain_id, signal_handler_options=SignalHandlerOptions.NO)
    monitor = RunMonitor(goal_xy=(scenario.goal[0], scenario.goal[1]), context=context)
    executor = SingleThreadedExecutor(context=context)
    executor.add_node(monitor)
    spin = lambda t: executor.spin_once(timeout_sec=t)  # noqa: E731
    failed: list[str] = []  # non-critical nodes that died
    try:
        status, result, codes, exit_failures, hung, cpu = _run_graph(args, setup, group, monitor, spin, stop, failed)
        ident = map_identity_or_unknown(map_path)
        summary = build_summary(run_name=run_name, scenario_name=scenario.name, scenario_file=scenario_file,
                                method=args.method, seed=args.seed, lockstep=args.lockstep, map_path=map_path,
                                ident=ident, bag_path=bag_path, codes=codes, exit_failures=exit_failures,
                                teardown_hangs=hung, failed=failed, result=result.as_dict(), node_cpu_s=cpu)
        summary_path = write_summary(run_dir, summary)
        write_run_info(bag_path, summary, ident, args.map_preset or maps.default_preset(scenario.name), args.params)
        print(summary_line(result, summary_path), flush=True)
    finally:  # after the summary: a teardown that hangs in DDS must not lose the run
        bounded_teardown([executor.shutdown, monitor.destroy_node, lambda: rclpy.try_shutdown(context=context)])
    return status


def _run_graph(args, setup: RunSetup, group, monitor, spin, stop, failed: list[str]):
    """Start the nodes, wait until ready, follow the mission, stop the children by pid:
    (status, the monitor's result, {node: exit code}, the nodes that did not exit 0,
    {process: CPU seconds} read just before the children were stopped)."""
    names, per_node, run_dir = setup.names, setup.per_node, setup.run_dir
    status = EXIT_OK
    outcome = None
    try:
        for name in names:
            group.start_python(name, node_argv(name, per_node[name], run_dir / "params", args.params))
        # 1) the graph comes up
        if not wait_ready(monitor, group, names, args.startup_timeout_s, spin, stop.check):
            outcome, status = "not_ready", EXIT_NOT_READY
        # 2) the mission
        if outcome is None:
            outcome = follow_mission(monitor, group, failed, respawn=args.respawn, timeout_s=args.timeout_s,
                                     quiet=args.quiet, spin=spin, check_stop=stop.check)
    except ChildCrashed as crash:
        child = crash.child
        print(f"[launch] node {child.name} crashed (exit {child.proc.returncode}); last log lines:\n"
              f"{child.log_tail(20)}", file=sys.stderr)
        outcome, status = "crashed", EXIT_NODE_FAILED
        monitor.result.message = f"{child.name} crashed"
    except KeyboardInterrupt:
        print("\n[launch] interrupted: stopping the graph", file=sys.stderr)
        outcome, status = "interrupted", EXIT_INTERRUPTED
    except RuntimeError as exc:
        if not stop:
            raise
        print(f"\n[launch] interrupted ({exc}): stopping the graph", file=sys.stderr)
        outcome, status = "interrupted", EXIT_INTERRUPTED
    finally:
        StopFlag.ignore()  # the clean-up runs to its end
        cpu = process_cpu_seconds(group)
        # a node's own shutdown may take 5 s to flush its publishers, then its DDS teardown; its
        # watchdogs end it within the grace (docs/robustness.md, "Shutdown"), which they derive from
        codes = group.stop_all(grace_s=LAUNCHER_GRACE_S)
        hung = teardown_hangs(group, codes)
        if hung:
            print(f"[launch] middleware teardown hung in {hung} (exit codes "
                  f"{ {n: codes[n] for n in hung} }); their messages were delivered", file=sys.stderr)
        result = monitor.finalize(outcome)
        status, exit_failures = account_failures(result, status, failed, codes, hung)
    return status, result, codes, exit_failures, hung, cpu


def process_cpu_seconds(group) -> dict[str, float]:
    """Where a run's CPU went: each running node's CPU seconds (`ProcessGroup.cpu_seconds`) and the
    launcher's own ('launch': this process, its monitor included). Never raises: a run is not lost
    for want of a figure."""
    import resource

    try:
        cpu = group.cpu_seconds()
    except Exception as exc:  # noqa: BLE001 - a figure, not the run
        print(f"[launch] CPU times unknown: {exc}", file=sys.stderr)
        cpu = {}
    own = resource.getrusage(resource.RUSAGE_SELF)
    cpu["launch"] = round(own.ru_utime + own.ru_stime, 3)
    return cpu
