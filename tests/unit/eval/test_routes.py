"""Route breakdown: a trajectory's terrain cost split inside / outside the rock fields."""
from __future__ import annotations

import numpy as np
import pytest

from nerf_nav.errors import ConfigError
from nerf_nav.eval.routes import (breakdown_runs, field_distance_m, resample_path, route_breakdown, run_breakdown,
                                  run_param_files,
                                  sim_pricing, summarise)
from nerf_nav.sim.world import GroundTruth


def grid(field: bool = True) -> GroundTruth:
    """20 x 20 m at 1 m; C* 0.5 outside, 2.0 in a field at rows 8-11 (y 8-12 m), cols 10-14 (x 10-15 m)."""
    h = w = 20
    mask = np.zeros((h, w), bool)
    if field:
        mask[8:12, 10:15] = True
    cost = np.where(mask, 2.0, 0.5).astype(np.float32)
    z = np.zeros((h, w), np.float32)
    return GroundTruth(cost=cost, passable_cost=cost, slope=z, roughness_m=z, rock_mask=np.zeros((h, w), bool),
                       rock_field_mask=mask, prior_cost=z, top_down_rgb=np.zeros((h, w, 3), np.uint8),
                       origin_xy=(0.0, 0.0), resolution_m=1.0)


def traj(*xy) -> list[list[float]]:
    return [[2.0 * i, x, y] for i, (x, y) in enumerate(xy)]


def test_resample_keeps_the_length_and_stays_on_the_segments():
    pts, ds = resample_path(np.array([[0.0, 0.0], [3.0, 4.0], [3.0, 4.0], [3.0, 10.0]]), 0.25)
    assert ds.sum() == pytest.approx(11.0)
    assert ds.max() <= 0.25 + 1e-12
    first = pts[: int(np.ceil(5.0 / 0.25))]
    np.testing.assert_allclose(first[:, 1], first[:, 0] * 4.0 / 3.0)  # on the first segment's line
    assert resample_path(np.zeros((1, 2)), 0.25)[0].shape == (0, 2)


@pytest.mark.parametrize("xy, step", [(np.zeros((3, 3)), 0.25), (np.array([[0.0, 0.0], [np.nan, 1.0]]), 0.25),
                                      (np.zeros((3, 2)), 0.0)])
def test_resample_rejects_bad_input(xy, step):
    with pytest.raises(ValueError):
        resample_path(xy, step)


def test_a_path_through_the_field_is_split_at_its_edges():
    b = route_breakdown(traj((0.5, 10.0), (7.5, 10.0), (19.5, 10.0)), grid())
    assert b["path_m"] == pytest.approx(19.0)
    assert b["field_m"] == pytest.approx(5.0)  # x 10-15
    assert b["terrain_cost_field"] == pytest.approx(10.0)
    assert b["terrain_cost_outside"] == pytest.approx(14.0 * 0.5)
    assert b["min_field_distance_m"] == 0.0 and b["off_grid_m"] == 0.0


def test_a_detour_is_priced_outside_and_says_how_close_it_came():
    b = route_breakdown(traj((0.5, 2.5), (19.5, 2.5)), grid())
    assert b["field_m"] == 0.0 and b["terrain_cost_field"] == 0.0
    assert b["terrain_cost_outside"] == pytest.approx(19.0 * 0.5)
    assert b["min_field_distance_m"] == pytest.approx(6.0)  # row 2 to row 8


def test_off_grid_driving_is_counted_not_priced():
    b = route_breakdown(traj((-5.0, 2.5), (5.0, 2.5)), grid())
    assert b["off_grid_m"] == pytest.approx(5.0)
    assert b["terrain_cost_outside"] == pytest.approx(2.5)


def test_a_site_without_fields_has_no_closest_approach():
    b = route_breakdown(traj((0.5, 2.5), (19.5, 2.5)), grid(field=False))
    assert b["min_field_distance_m"] is None and b["field_m"] == 0.0
    assert np.isinf(field_distance_m(grid(field=False))).all()


def test_run_breakdown_keeps_the_residual_against_the_recorded_cost():
    summary = {"run": "r", "method": "m", "seed": 3, "outcome": "reached", "collisions": 2, "field_collisions": 1,
               "true_cost": 10.0 + 7.0 + 2.0 + 0.25, "trajectory": traj((0.5, 10.0), (19.5, 10.0))}
    row = run_breakdown(summary, grid())
    assert row["true_cost_residual"] == pytest.approx(0.25)
    assert row["seed"] == 3 and row["field_collisions"] == 1
    with pytest.raises(ValueError, match="trajectory"):
        run_breakdown({k: v for k, v in summary.items() if k != "trajectory"}, grid())
    with pytest.raises(ValueError, match="rows"):
        route_breakdown([[0.0, 1.0]], grid())
    with pytest.raises(ValueError, match="true_cost"):
        run_breakdown({**summary, "true_cost": float("nan")}, grid())


def test_the_rock_that_stops_a_stuck_run_costs_nothing():
    # sim/rover.py: the hazardous contact counts as a collision and adds no cost
    summary = {"run": "r", "method": "m", "seed": 0, "outcome": "stuck", "stuck": True, "collisions": 3,
               "field_collisions": 1, "true_cost": 10.0 + 7.0 + 2.0, "trajectory": traj((0.5, 10.0), (19.5, 10.0))}
    assert run_breakdown(summary, grid())["true_cost_residual"] == pytest.approx(0.0)
    assert run_breakdown({**summary, "stuck": False, "outcome": "reached"}, grid())["true_cost_residual"] == \
        pytest.approx(-1.0)


def test_breakdown_runs_skips_a_bad_run_and_keeps_the_rest():
    good = {"run": "a", "scenario": "s", "map_hash": "h", "method": "m", "seed": 0, "outcome": "reached",
            "collisions": 0, "true_cost": 9.5, "trajectory": traj((0.5, 2.5), (19.5, 2.5))}
    bad = [{**good, "run": "nan", "trajectory": [[0.0, float("nan"), 1.0], [2.0, 1.0, 1.0]]},
           {**good, "run": "flat", "trajectory": [0.0, 1.0]}, {k: v for k, v in good.items() if k != "true_cost"}]
    calls = []
    gt = grid()
    out = breakdown_runs([("x", "d", [good, *bad])], lambda s: gt, skipped=lambda s, e: calls.append(s["run"]))
    assert list(out) == ["x/s/h"] and [r["run"] for r in out["x/s/h"]["runs"]] == ["a"]
    assert calls == ["nan", "flat", "a"]
    assert out["x/s/h"]["methods"]["m"]["max_abs_true_cost_residual"] == pytest.approx(0.0)
    with pytest.raises(ValueError):
        breakdown_runs([("x", "d", bad[:1])], lambda s: gt)  # without `skipped`, the error is raised
    with pytest.raises(ValueError, match="labels"):
        breakdown_runs([("x", "d", [good]), ("x", "e", [good])], lambda s: gt)


def test_each_run_is_priced_with_its_own_contact_cost():
    base = {"run": "a", "scenario": "s", "map_hash": "h", "method": "m", "seed": 0, "outcome": "reached",
            "collisions": 2, "trajectory": traj((0.5, 2.5), (19.5, 2.5))}
    cheap = {**base, "true_cost": 9.5 + 2 * 1.0, "params_sha256": None}
    dear = {**base, "run": "b", "seed": 1, "true_cost": 9.5 + 2 * 5.0, "params_sha256": "f" * 64}
    gt = grid()
    out = breakdown_runs([("x", "d", [cheap, dear])], lambda s: gt,
                         contact_cost=lambda s: 1.0 if s["params_sha256"] is None else 5.0)
    assert [r["true_cost_residual"] for r in out["x/s/h"]["runs"]] == pytest.approx([0.0, 0.0])
    # one cost for both: the dearer run's contacts are mispriced by 2 x 4
    out = breakdown_runs([("x", "d", [cheap, dear])], lambda s: gt, contact_cost=1.0)
    assert [r["true_cost_residual"] for r in out["x/s/h"]["runs"]] == pytest.approx([0.0, 8.0])


def test_run_param_files_finds_a_run_s_file_by_its_hash(tmp_path):
    a, b = tmp_path / "a.yaml", tmp_path / "b.yaml"
    known = {"1" * 64: a, "2" * 64: b}
    assert run_param_files({"params_sha256": "2" * 64}, known) == (b,)
    assert run_param_files({"params_sha256": None}, known) == ()  # the run had no override file
    assert run_param_files({"run": "old"}, known) is None  # written before runs recorded the hash
    assert run_param_files({"run": "r7", "params_sha256": "3" * 64}, known) is None  # edited or removed since


def test_summarise_counts_entries_and_takes_medians_per_method():
    gt = grid()
    through = {"method": "a", "seed": 0, "outcome": "reached", "collisions": 0, "true_cost": 17.0,
               "trajectory": traj((0.5, 10.0), (19.5, 10.0))}
    around = {**through, "seed": 1, "outcome": "stuck", "true_cost": 9.5, "trajectory": traj((0.5, 2.5), (19.5, 2.5))}
    s = summarise([run_breakdown(through, gt), run_breakdown(around, gt), run_breakdown({**around, "method": "b"}, gt)])
    assert s["a"]["n"] == 2 and s["a"]["entered_field"] == 1 and s["a"]["reached"] == 1
    assert s["a"]["median_field_m"] == pytest.approx(2.5)
    assert s["a"]["median_min_field_distance_m"] == pytest.approx(3.0)
    assert s["b"]["entered_field"] == 0 and s["b"]["median_terrain_cost_outside"] == pytest.approx(9.5)


def _load_script():
    from support.scripts import load_script

    return load_script("eval_routes.py")


def test_the_script_prices_each_run_on_its_own_seeds_ground_truth(tmp_path):
    import json

    from nerf_nav.eval.report import render

    runs = tmp_path / "experiment_x" / "runs"
    line = traj(*[(x, 40.0) for x in np.linspace(25.0, 95.0, 15)])  # tiny_small_rocks: start to goal, straight
    for seed, outcome in ((0, "reached"), (1, "stuck"), (2, "running")):
        (runs / f"r{seed}").mkdir(parents=True)
        (runs / f"r{seed}" / "summary.json").write_text(json.dumps(
            {"run": f"r{seed}", "scenario": "tiny_small_rocks", "method": "none", "seed": seed, "map_hash": "h",
             "outcome": outcome, "true_cost": 50.0, "collisions": 3, "trajectory": line}))
    (runs / "half").mkdir()
    (runs / "half" / "summary.json").write_text("{")  # a run killed while writing: skipped
    out = tmp_path / "docs" / "results" / "route_breakdown.json"
    assert _load_script().main([str(tmp_path / "experiment_x") + "=pilot", "--out", str(out)]) == 0
    r = json.loads(out.read_text())
    g = r["groups"]["pilot/tiny_small_rocks/h"]
    assert [row["seed"] for row in g["runs"]] == [0, 1]  # terminal runs only
    a, b = g["runs"]
    assert a["field_m"] > 0 and a["min_field_distance_m"] == 0.0  # the straight line crosses the field
    assert a["path_m"] == pytest.approx(70.0)
    assert a["terrain_cost_field"] != b["terrain_cost_field"]  # the seed places the rocks: its own truth
    assert g["methods"]["none"]["entered_field"] == 2
    table = render("route_breakdown", tmp_path)
    assert "| pilot | tiny_small_rocks | h | none | 2 | 1 | 0 | 2 |" in table, table
    assert _load_script().main([str(tmp_path / "nowhere"), "--out", str(out)]) == 2
    with pytest.raises(SystemExit):
        _load_script().main([str(tmp_path / "experiment_x"), "--step-m", "0", "--out", str(out)])


def test_the_script_prices_each_run_with_the_parameter_file_it_names(tmp_path, capsys):
    import json

    import yaml

    from nerf_nav.experiment.runner import file_sha256

    dear = tmp_path / "dear.yaml"
    dear.write_text(yaml.safe_dump({"sim_node": {"ros__parameters": {"rover": {"rock_contact_cost": 7.0}}}}))
    runs = tmp_path / "experiment_x" / "runs"
    line = traj(*[(x, 40.0) for x in np.linspace(25.0, 95.0, 15)])
    named = {"shipped": None, "dear": file_sha256(dear), "edited": "9" * 64}
    for name, sha in named.items():
        (runs / name).mkdir(parents=True)
        (runs / name / "summary.json").write_text(json.dumps(
            {"run": name, "scenario": "tiny_small_rocks", "method": name, "seed": 0, "map_hash": "h",
             "outcome": "reached", "true_cost": 50.0, "collisions": 3, "trajectory": line, "params_sha256": sha}))
    out = tmp_path / "rb.json"
    assert _load_script().main([str(tmp_path / "experiment_x"), "--params", str(dear), "--out", str(out)]) == 0
    assert "edited since the run" in capsys.readouterr().err
    r = json.loads(out.read_text())
    rows = {row["run"]: row for row in r["groups"]["experiment_x/tiny_small_rocks/h"]["runs"]}
    # same path and contacts: the residuals differ by the 3 contacts' price, 7 for the file it named, 1 shipped
    assert rows["shipped"]["true_cost_residual"] - rows["dear"]["true_cost_residual"] == pytest.approx(3 * 6.0)
    # the unknown hash falls back to --params, and the JSON says it was not found by hash
    assert rows["edited"]["true_cost_residual"] == pytest.approx(rows["dear"]["true_cost_residual"])
    pricing = {(tuple(p["param_files"]), p["found_by_hash"]): (p["runs"], p["rock_contact_cost"]) for p in r["pricing"]}
    assert pricing == {((), True): (1, 1.0), ((str(dear),), True): (1, 7.0), ((str(dear),), False): (1, 7.0)}
    # without --params the edited run is priced with the shipped values
    assert _load_script().main([str(tmp_path / "experiment_x"), "--out", str(out)]) == 0
    rows = {row["run"]: row for row in json.loads(out.read_text())["groups"]["experiment_x/tiny_small_rocks/h"]["runs"]}
    assert rows["edited"]["true_cost_residual"] == pytest.approx(rows["shipped"]["true_cost_residual"])


def test_the_script_on_a_site_without_fields(tmp_path, capsys):
    import json

    import yaml

    from nerf_nav.paths import scenario_path

    site = yaml.safe_load(scenario_path("tiny").read_text())
    site["rock_fields"] = []
    yaml_file = tmp_path / "open_ground.yaml"
    yaml_file.write_text(yaml.safe_dump(site))
    runs = tmp_path / "experiment_y" / "runs" / "r0"
    runs.mkdir(parents=True)
    runs.joinpath("summary.json").write_text(json.dumps(
        {"run": "r0", "scenario": "tiny", "scenario_file": str(yaml_file), "method": "none", "seed": 0,
         "map_hash": "h", "outcome": "reached", "true_cost": 5.0, "collisions": 0,
         "trajectory": traj((25.0, 40.0), (60.0, 40.0))}))
    out = tmp_path / "route_breakdown.json"
    assert _load_script().main([str(tmp_path / "experiment_y"), "--out", str(out)]) == 0
    g = json.loads(out.read_text())["groups"]["experiment_y/tiny/h"]
    assert g["methods"]["none"]["median_min_field_distance_m"] is None
    assert "n/a (no fields)" in capsys.readouterr().out


def test_pricing_is_the_simulator_config_under_the_run_overrides(tmp_path):
    import yaml

    from nerf_nav.paths import node_params

    shipped = yaml.safe_load(node_params("sim_node").read_text())["sim_node"]["ros__parameters"]
    assert sim_pricing() == (shipped["cost_cell_m"], shipped["rover"]["rock_contact_cost"])
    nested = tmp_path / "nested.yaml"
    nested.write_text(yaml.safe_dump({"sim_node": {"ros__parameters": {"rover": {"rock_contact_cost": 3.0}}},
                                      "arc_selector": {"ros__parameters": {"v_m_s": 1.0}}}))
    cell = tmp_path / "cell.yaml"
    cell.write_text(yaml.safe_dump({"sim_node": {"ros__parameters": {"cost_cell_m": 0.5}}}))
    assert sim_pricing([nested]) == (shipped["cost_cell_m"], 3.0)
    assert sim_pricing([nested, cell]) == (0.5, 3.0)  # later files win, key by key
    other = tmp_path / "other.yaml"
    other.write_text(yaml.safe_dump({"stereo_costmap": {"ros__parameters": {"w_contrast": 6.0}}}))
    assert sim_pricing([other]) == sim_pricing()  # no sim_node section: the shipped values
    dotted = tmp_path / "dotted.yaml"
    dotted.write_text(yaml.safe_dump({"sim_node": {"ros__parameters": {"rover.rock_contact_cost": 2.0}}}))
    assert sim_pricing([dotted])[1] == 2.0
    # a wildcard section applies too, under the file's node section
    wild = tmp_path / "wild.yaml"
    wild.write_text(yaml.safe_dump({"/**": {"ros__parameters": {"cost_cell_m": 2.0, "rover.rock_contact_cost": 4.0}},
                                    "sim_node": {"ros__parameters": {"cost_cell_m": 0.25}}}))
    assert sim_pricing([wild]) == (0.25, 4.0)
    assert sim_pricing([wild, cell]) == (0.5, 4.0)


@pytest.mark.parametrize("text, match", [
    ("sim_node: {ros__parameters: {cost_cell_m: 0.0}}", "cost_cell_m .* must be > 0"),
    ("sim_node: {ros__parameters: {cost_cell_m: .nan}}", "cost_cell_m .* must be > 0"),
    ("sim_node: {ros__parameters: {rover: {rock_contact_cost: -1}}}", "rock_contact_cost .* must be >= 0"),
    ("sim_node: {ros__parameters: {cost_cell_m: fine}}", "not a number"),
    ("sim_node: {ros__parameters: [1, 2]}", "not a mapping"),
    ("/**: {ros__parameters: {cost_cell_m: -2}}", "cost_cell_m .* must be > 0"),
    ("sim_node: [1, 2]", "not a mapping"),
    ("[1, 2]", "not a mapping"),
    ("sim_node: [", "sim parameters"),
])
def test_bad_pricing_overrides_are_a_clear_error(tmp_path, text, match):
    f = tmp_path / "p.yaml"
    f.write_text(text)
    with pytest.raises(ConfigError, match=match) as err:
        sim_pricing([f])
    assert "p.yaml" in str(err.value)  # the error names the file the bad value came from


def test_a_missing_overrides_file_is_a_clear_error(tmp_path):
    with pytest.raises(ConfigError, match="gone.yaml"):
        sim_pricing([tmp_path / "gone.yaml"])
