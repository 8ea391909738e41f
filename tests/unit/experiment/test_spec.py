"""Experiment specs: the shipped ones, validation, where maps and runs go, resume."""
import json
import sys
from pathlib import Path

import pytest

from nerf_nav.experiment import runner, sweep
from nerf_nav.experiment.runner import build_map_command, finished_here, launch_command
from nerf_nav.experiment.spec import SpecError, generated_path, load_spec, map_path, parse_spec, spec_path
from nerf_nav.paths import REPO_ROOT

sys.path.insert(0, str(REPO_ROOT / "scripts"))

#: Planning figures for the default spec on 2 cores (fresh clone): set-up, one default
#: map build, one 345 m lockstep run with 2 in parallel (per run, wall).
SETUP_MIN, MAP_BUILD_MIN, RUN_S = 2.0, 7.5, 17.0


def test_default_spec_fits_90_minutes_and_holds_out_generated_sites():
    spec = load_spec("default")
    assert spec.source == REPO_ROOT / "ros_ws/src/nerf_nav/config/experiments/default.yaml"
    minutes = SETUP_MIN + len(spec.maps()) * MAP_BUILD_MIN + len(spec.runs()) * RUN_S / 60.0
    assert minutes <= 90.0 * 0.9, minutes  # 10 % margin for a busy host
    tune = {s.name for s in spec.sites if s.set == "tune"}
    report = [s for s in spec.sites if s.set == "report"]
    assert tune == {"small_rocks", "medium_rocks"}
    assert report and all(s.generate is not None for s in report) and not tune & {s.name for s in report}
    assert set(spec.methods) >= {"none", "krr_nerf", "krr_position"} and spec.workers == 2
    assert spec.out == REPO_ROOT / "docs" / "results" / "experiment"


def test_full_spec_has_three_maps_per_site_and_25_paired_seeds():
    spec = load_spec("full")
    assert len(spec.seeds) >= 25
    assert all(len(s.map_seeds) >= 3 and None not in s.map_seeds for s in spec.sites)
    assert {s.set for s in spec.sites} == {"tune", "report"}
    runs = spec.runs()
    assert len(runs) == len(spec.sites) * 3 * len(spec.seeds) * len(spec.methods)
    assert len({r.run_dir for r in runs}) == len(runs)  # one directory per run


def test_quick_spec_is_the_tiny_sites():
    spec = load_spec(REPO_ROOT / "ros_ws/src/nerf_nav/config/experiments/quick.yaml")
    assert [s.name for s in spec.sites] == ["tiny", "tiny_small_rocks"]
    assert spec.params == REPO_ROOT / "tests" / "system" / "tiny_cycle.yaml" and spec.params.exists()
    assert [m.preset for m in spec.maps()] == ["tiny", "tiny"]
    assert [m.path for m in spec.maps()] == [REPO_ROOT / "data/maps/tiny.nerfmap",
                                             REPO_ROOT / "data/maps/tiny_small_rocks.nerfmap"]
    assert len(spec.runs()) == 12 and spec.workers == 2
    assert all(r.record for r in spec.runs())  # every bag is read by the system test


@pytest.mark.parametrize("record, recorded", [("none", 0), ("first_seed", 8), ("all", 16)])
def test_record_picks_the_runs_that_record_a_bag(record, recorded):
    runs = parse_spec(_raw(record=record)).runs()  # 2 sites x 2 maps x 2 methods x 2 seeds = 16
    assert sum(r.record for r in runs) == recorded
    assert all(r.seed == 0 for r in runs if r.record) or record == "all"


def _raw(**kw):
    raw = {"methods": ["none", "krr_nerf"], "seeds": [0, 1], "maps": {"seeds": [0, 1]},
           "sites": {"tune": ["tiny"], "report": [{"generate": 7, "rocks": "small"}]}}
    raw.update(kw)
    return raw


@pytest.mark.parametrize("bad", [
    {"methods": ["none", "teleport"]},
    {"methods": ["none", "none"]},
    {"seeds": [1, 1]},
    {"seeds": "ten"},
    {"maps": {"seeds": [0, 0]}},
    {"sites": {"tune": ["tiny"], "report": ["tiny"]}},  # a site in both sets
    {"sites": {"train": ["tiny"]}},
    {"sites": {"report": [{"generate": 7}]}},  # rocks kind needed to name the site
    {"sites": {"report": [{"generate": 7, "rocks": "huge"}]}},
    {"colour": "blue"},
    {"record": "some"},
    {"maps": {"seeds": [0], "detail_fraction": 1.5}},
    {"maps": {"seeds": [0], "detail_fraction": "wide"}},
])
def test_invalid_specs_are_refused(bad):
    with pytest.raises(SpecError):
        parse_spec(_raw(**bad))


def test_detail_patch_maps_have_their_own_files_and_build_flag(tmp_path):
    spec = parse_spec(_raw(out=str(tmp_path / "out"), maps={"seeds": [1], "detail_fraction": 0.45}))
    maps = {m.key: m for m in spec.maps()}
    assert set(maps) == {"tiny_seed1_detail45", "generated_7_small_seed1_detail45"}
    m = maps["tiny_seed1_detail45"]
    # the same capture as the plain map of that seed, another model
    assert m.capture_dir == parse_spec(_raw(maps={"seeds": [1]})).maps()[0].capture_dir
    cmd = build_map_command(m)
    assert cmd[cmd.index("--detail-fraction") + 1] == "0.45"
    assert {r.map_key for r in spec.runs()} == set(maps)
    assert "--detail-fraction" not in build_map_command(parse_spec(_raw()).maps()[0])


def test_generated_site_maps_and_runs_stay_in_the_checkout(tmp_path):
    spec = parse_spec(_raw(out=str(tmp_path / "out")))
    gen = spec.sites[1]
    assert gen.name == "generated_7_small" and gen.scenario_file == generated_path(7, "small")
    assert gen.scenario_file.parent == REPO_ROOT / "data" / "scenarios"
    maps = {m.key: m for m in spec.maps()}
    assert set(maps) == {"tiny_seed0", "tiny_seed1", "generated_7_small_seed0", "generated_7_small_seed1"}
    m = maps["generated_7_small_seed1"]
    assert m.capture_dir == REPO_ROOT / "data" / "captures" / "generated_7_small_default_seed1"
    cmd = build_map_command(m)
    assert cmd[cmd.index("--seed") + 1] == "1" and cmd[cmd.index("--out") + 1] == str(m.path)
    runs = spec.runs()
    assert len(runs) == 2 * 2 * 2 * 2
    assert {r.run_dir.parent for r in runs} == {tmp_path / "out" / "runs"}
    assert "generated_7_small_m1_krr_nerf_s0" in {r.name for r in runs}


def test_scenario_path_elsewhere_keeps_maps_and_runs_in_the_checkout(tmp_path):
    """A scenario YAML outside config/scenarios: its map is data/maps/<name>.nerfmap and
    its runs are under --out, not next to the YAML."""
    import run_experiment

    site_dir = tmp_path / "elsewhere"
    site_dir.mkdir()
    yaml_file = site_dir / "heldout_site.yaml"
    yaml_file.write_text((REPO_ROOT / "ros_ws/src/nerf_nav/config/scenarios/tiny.yaml").read_text())
    out = tmp_path / "results"
    args = run_experiment.parse_args(["--scenarios", str(yaml_file), "--methods", "none", "--seed-list", "3",
                                      "--map-seeds", "2", "--out", str(out)])
    spec = run_experiment.make_spec(args)
    [m] = spec.maps()
    assert m.path == REPO_ROOT / "data" / "maps" / "heldout_site_seed2.nerfmap"
    assert m.scenario_file == yaml_file
    [run] = spec.runs()
    assert run.run_dir == out / "runs" / "heldout_site_m2_none_s3"
    cmd = launch_command(run, 117)
    assert cmd[cmd.index("--map") + 1] == str(m.path) and cmd[cmd.index("--run-dir") + 1] == str(run.run_dir)
    assert cmd[cmd.index("--scenario") + 1] == str(yaml_file) and cmd[cmd.index("--domain-id") + 1] == "117"
    assert not any(p.parent == site_dir for p in (m.path, run.run_dir))
    # without --map-seeds: the unseeded map and the old run names
    spec = run_experiment.make_spec(run_experiment.parse_args(["--scenarios", str(yaml_file), "--out", str(out)]))
    assert spec.maps()[0].path == map_path("heldout_site", None) == REPO_ROOT / "data/maps/heldout_site.nerfmap"
    assert "heldout_site_none_s0" in {r.run_dir.name for r in spec.runs()}


def test_resume_needs_the_same_map_hash(tmp_path):
    spec = parse_spec(_raw(out=str(tmp_path / "out"), methods=["none"], seeds=[0],
                           sites={"tune": ["tiny"]}, maps={"seeds": [0]}))
    spec.maps_dir = tmp_path / "maps"
    [run] = spec.runs()
    run.run_dir.mkdir(parents=True)
    (run.run_dir / "summary.json").write_text(json.dumps({"outcome": "reached", "map_hash": "aaa"}))
    (run.run_dir / "launch.log").write_text("...")
    assert finished_here(run.run_dir) and finished_here(run.run_dir, "aaa") and not finished_here(run.run_dir, "bbb")
    maps, todo, kept = sweep.plan(spec, {"tiny_seed0": {"map_hash": "aaa"}})
    assert (maps, todo, kept) == ([], [], [run])
    maps, todo, kept = sweep.plan(spec, {"tiny_seed0": {"map_hash": "bbb"}})  # the map was rebuilt
    assert (maps, todo, kept) == ([], [run], [])
    maps, todo, kept = sweep.plan(spec, {})  # no map here: build it, run again
    assert [m.key for m in maps] == ["tiny_seed0"] and todo == [run]


def test_spec_names_resolve_to_config_experiments():
    assert spec_path("quick") == REPO_ROOT / "ros_ws/src/nerf_nav/config/experiments/quick.yaml"
    with pytest.raises(SpecError):
        load_spec("no_such_spec")


def test_run_experiment_dry_run_prints_the_plan(capsys, tmp_path):
    import run_experiment

    assert run_experiment.main(["--spec", "full", "--dry-run", "--out", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    spec = load_spec("full")
    assert f"{len(spec.runs())} runs" in out and f"{len(spec.maps())} maps" in out
    assert run_experiment.main(["--spec", "no_such_spec", "--dry-run"]) == 2

    # the runs to do are priced at their own site's mean task time so far, not one pooled rate
    site = spec.sites[0].name
    for seed, wall in ((0, 300.0), (1, 420.0)):
        run_dir = tmp_path / "runs" / f"{site}_m0_none_s{seed}"
        run_dir.mkdir(parents=True)
        (run_dir / "summary.json").write_text(json.dumps(
            {"scenario": site, "map_seed": 0, "method": "none", "seed": seed, "outcome": "reached",
             "task_wall_s": wall}))
    assert run_experiment.main(["--spec", "full", "--scenarios", site, "--dry-run", "--out", str(tmp_path)]) == 0
    n_todo = sum(1 for j in spec.runs() if j.site == site)
    assert f"runs: {n_todo * 360.0 / 3600.0:.1f} core-hours ({site} at the mean task time of its finished runs)" \
        in capsys.readouterr().out


def test_projected_core_hours_prices_each_site_at_its_own_rate():
    task_s = sweep.task_seconds_by_site([{"scenario": "a", "task_wall_s": 100.0}, {"scenario": "a", "task_wall_s": 300.0},
                                         {"scenario": "b"}])
    assert task_s == {"a": [100.0, 300.0]}
    assert sweep.projected_core_hours(["a", "a", "b"], task_s, 36.0) == pytest.approx((200.0 * 2 + 36.0) / 3600.0)
    assert sweep.projected_core_hours(["b"], task_s, None) is None
    assert sweep.projected_core_hours([], task_s, None) == 0.0


def test_spec_narrowed_by_sites_methods_and_map_seeds():
    import run_experiment

    spec = run_experiment.make_spec(run_experiment.parse_args(
        ["--spec", "full", "--scenarios", "medium_rocks", "--methods", "none", "--map-seeds", "2"]))
    assert [s.name for s in spec.sites] == ["medium_rocks"] and spec.methods == ("none",)
    assert [m.key for m in spec.maps()] == ["medium_rocks_seed2"]
    assert {r.map_seed for r in spec.runs()} == {2} and len(spec.runs()) == len(spec.seeds)
    with pytest.raises(SpecError, match="map seeds"):
        run_experiment.make_spec(run_experiment.parse_args(["--spec", "full", "--map-seeds", "7"]))


def test_generated_scenario_is_made_in_data_scenarios(tmp_path):
    from nerf_nav.experiment.runner import ensure_scenario
    from nerf_nav.sim.scenario import load_scenario

    target = tmp_path / "scen" / "generated_5_medium.yaml"
    assert ensure_scenario(target, (5, "medium")) == target
    assert load_scenario(target).name == "generated_5_medium"
    first = target.read_text()
    ensure_scenario(target, (5, "medium"))  # present: kept as it is
    assert target.read_text() == first
    assert Path(ensure_scenario(tmp_path / "missing.yaml", None)) == tmp_path / "missing.yaml"


def test_measured_rate_reads_both_timing_formats():
    assert sweep.measured_rate({"runs_per_core_hour": 106.4}) == 106.4
    assert sweep.measured_rate({"runs_done": 100, "runs_s": 1800.0, "jobs": 2}) == pytest.approx(100.0)
    assert sweep.measured_rate({"runs_done": 0}) is None


def test_resume_committed_needs_map_params_and_time_limit(tmp_path):
    params = tmp_path / "params.yaml"
    params.write_text("stereo_costmap: {ros__parameters: {w_contrast: 6.0}}\n")
    spec = parse_spec(_raw(out=str(tmp_path / "out"), methods=["none"], seeds=[0], params=str(params),
                           sites={"tune": ["tiny"]}, maps={"seeds": [0]}))
    spec.maps_dir = tmp_path / "maps"
    [run] = spec.runs()
    run.run_dir.mkdir(parents=True)
    summary = {"outcome": "reached", "map_hash": "aaa", "params_sha256": runner.params_sha256(params),
               "timeout_s": run.timeout_s}
    (run.run_dir / "summary.json").write_text(json.dumps(summary))  # committed: no launch.log
    infos = {"tiny_seed0": {"map_hash": "aaa"}}
    assert sweep.plan(spec, infos)[1] == [run]  # by default a fresh clone re-runs it
    assert sweep.plan(spec, infos, resume_committed=True)[2] == [run]
    assert sweep.plan(spec, {"tiny_seed0": {"map_hash": "bbb"}}, resume_committed=True)[1] == [run]
    for changed in ({"params_sha256": None}, {"timeout_s": run.timeout_s + 1}, {"outcome": "running"}):
        (run.run_dir / "summary.json").write_text(json.dumps({**summary, **changed}))
        assert sweep.plan(spec, infos, resume_committed=True)[1] == [run], changed
    old = {k: v for k, v in summary.items() if k != "params_sha256"}  # written before the field existed
    (run.run_dir / "summary.json").write_text(json.dumps(old))
    assert sweep.plan(spec, infos, resume_committed=True)[1] == [run]
    params.write_text("stereo_costmap: {ros__parameters: {w_contrast: 5.0}}\n")  # the profile changed
    (run.run_dir / "summary.json").write_text(json.dumps(summary))
    assert sweep.plan(spec, infos, resume_committed=True)[1] == [run]


def test_collect_gathers_the_whole_plan_from_summaries(tmp_path):
    spec = parse_spec(_raw(out=str(tmp_path / "out"), methods=["none", "krr_nerf"], seeds=[0, 1],
                           sites={"tune": ["tiny"]}, maps={"seeds": [0]}))
    spec.maps_dir = tmp_path / "maps"
    runs = spec.runs()
    # reached, failed for good (a row that says why), interrupted (missing), no summary (missing)
    for job, outcome in zip(runs[:3], ("reached", "failed", "interrupted")):
        job.run_dir.mkdir(parents=True)
        job.run_dir.joinpath("summary.json").write_text(json.dumps(
            {"scenario": job.site, "method": job.method, "seed": job.seed, "outcome": outcome, "reached": True}))
    rows, missing = sweep.collect(spec)
    assert [(r["method"], r["seed"], r["outcome"]) for r in rows] == [
        (runs[0].method, runs[0].seed, "reached"), (runs[1].method, runs[1].seed, "failed")]
    assert missing == runs[2:]
    sweep.write_outputs(spec, rows)
    assert (spec.out / "runs.csv").read_text().count("\n") == 3 and (spec.out / "table.md").exists()


EXPERIMENTS = REPO_ROOT / "ros_ws" / "src" / "nerf_nav" / "config" / "experiments"


def _keys(tree: dict, prefix: str = "") -> dict:
    """{'a.b': value} of a nested YAML mapping."""
    out = {}
    for k, v in tree.items():
        out.update(_keys(v, f"{prefix}{k}.") if isinstance(v, dict) else {f"{prefix}{k}": v})
    return out


@pytest.mark.parametrize("path", sorted(p for p in EXPERIMENTS.glob("*.yaml") if not p.stem.endswith("_params")),
                         ids=lambda p: p.stem)
def test_every_shipped_spec_loads_and_overrides_only_parameters_the_nodes_declare(path):
    import yaml

    spec = load_spec(path)
    assert spec.name == path.stem
    if spec.params is None:
        return
    assert spec.params.is_file(), spec.params
    for node, section in yaml.safe_load(spec.params.read_text()).items():
        shipped = _keys(yaml.safe_load((EXPERIMENTS.parent / f"{node}.yaml").read_text())[node]["ros__parameters"])
        for key, value in _keys(section["ros__parameters"]).items():
            assert key in shipped, f"{spec.params.name}: {node}.{key} is not a parameter of {node}"
            assert type(value) is type(shipped[key]), f"{spec.params.name}: {node}.{key} = {value!r}"


def test_timing_of_a_resumed_sweep_adds_a_piece_and_a_fresh_whole_sweep_starts_afresh():
    older = {"runs_done": 125, "sweep_s": 4468.3, "slots": 2, "machine": "m"}  # a file written before pieces
    second = sweep.accumulate_timing(older, {"runs_done": 100, "sweep_s": 3000.0, "scope": "b maps 0"}, resumes=True)
    assert [p["runs_done"] for p in second["pieces"]] == [125, 100]
    assert second["pieces"][0]["machine"] == "m" and second["pieces"][1]["scope"] == "b maps 0"
    assert (second["pieces_runs_done"], second["pieces_sweep_s"]) == (225, 7468.3)
    assert second["runs_done"] == 100  # the sweep's own fields stay the latest sweep's
    third = sweep.accumulate_timing(second, {"runs_done": 10, "sweep_s": 60.0}, resumes=True)
    assert [p["runs_done"] for p in third["pieces"]] == [125, 100, 10] and "pieces" not in third["pieces"][0]
    fresh = sweep.accumulate_timing(third, {"runs_done": 1500, "sweep_s": 9.0}, resumes=False)
    assert [p["runs_done"] for p in fresh["pieces"]] == [1500] and fresh["pieces_sweep_s"] == 9.0
    assert sweep.accumulate_timing(None, {"runs_done": 3, "sweep_s": 1.0}, resumes=True)["pieces_runs_done"] == 3


def test_a_sweep_driver_is_interrupted_by_sigint_even_if_it_inherited_it_ignored_and_by_sigterm():
    import os
    import signal

    before = signal.signal(signal.SIGINT, signal.SIG_IGN)  # as a shell's background job starts it
    term_before = signal.getsignal(signal.SIGTERM)
    try:
        for sig in (signal.SIGINT, signal.SIGTERM):
            with pytest.raises(KeyboardInterrupt, match=signal.Signals(sig).name):
                with sweep.interrupt_on_signals():
                    os.kill(os.getpid(), sig)
                    for _ in range(1000):  # the handler runs between bytecodes of the main thread
                        pass
        assert signal.getsignal(signal.SIGINT) is signal.SIG_IGN  # restored afterwards
        assert signal.getsignal(signal.SIGTERM) == term_before
    finally:
        signal.signal(signal.SIGINT, before)
