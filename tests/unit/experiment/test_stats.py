"""Experiment statistics against known values (closed forms, exact binomial sums)."""
import math

import numpy as np
import pytest

from nerf_nav.experiment import stats
from nerf_nav.experiment.aggregate import aggregate, compare_table, markdown_table


def _wilson_closed_form(k, n, z=1.959963984540054):
    p = k / n
    centre = (p + z * z / (2 * n)) / (1 + z * z / n)
    half = z / (1 + z * z / n) * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n))
    return centre - half, centre + half


@pytest.mark.parametrize("k,n", [(4, 10), (6, 10), (0, 10), (10, 10), (13, 25)])
def test_wilson_interval_matches_the_closed_form(k, n):
    low, high = stats.wilson_interval(k, n)
    ref = _wilson_closed_form(k, n)
    assert low == pytest.approx(ref[0], abs=1e-9) and high == pytest.approx(ref[1], abs=1e-9)


def test_wilson_interval_known_values():
    # 4/10 and 6/10: the intervals that make 10 seeds too few to tell the methods apart
    assert stats.wilson_interval(4, 10) == pytest.approx((0.1682, 0.6873), abs=1e-4)
    assert stats.wilson_interval(6, 10) == pytest.approx((0.3127, 0.8318), abs=1e-4)
    assert all(math.isnan(v) for v in stats.wilson_interval(0, 0))


def test_mcnemar_exact_counts_only_discordant_pairs():
    # b = 8 pairs only the method reached, c = 1 only the baseline; 5 concordant pairs
    method = [1] * 8 + [0] + [1, 1, 0, 0, 1]
    base = [0] * 8 + [1] + [1, 1, 0, 0, 1]
    r = stats.mcnemar_exact(method, base)
    assert (r["b"], r["c"]) == (8, 1)
    assert r["p"] == pytest.approx(2 * (1 + 9) / 2**9)  # 2 P(X <= 1), X ~ Bin(9, 1/2) = 0.0390625
    assert stats.mcnemar_exact([1, 0, 1], [1, 0, 1])["p"] == 1.0  # no discordant pair
    assert stats.mcnemar_exact([1] * 5, [0] * 5)["p"] == pytest.approx(2 / 32)
    with pytest.raises(ValueError):
        stats.mcnemar_exact([1], [1, 0])


def test_paired_bootstrap_uses_the_pairing():
    rng = np.random.default_rng(1)
    base = rng.normal(100.0, 40.0, 25)  # large spread between pairs ...
    method = base - 5.0 + rng.normal(0.0, 1.0, 25)  # ... small, consistent improvement within each pair
    r = stats.paired_bootstrap(method, base)
    assert r["n"] == 25 and r["mean"] == pytest.approx(float(np.mean(method - base)))
    assert r["low"] < r["mean"] < r["high"] < 0.0  # significant only because pairs are kept together
    assert r["high"] - r["low"] < 2.0
    # the same values with the pairing broken: the interval is wide and straddles 0
    shuffled = stats.paired_bootstrap(method, rng.permutation(base))
    assert shuffled["low"] < 0.0 < shuffled["high"] or shuffled["high"] - shuffled["low"] > 10.0
    # seeded: the same interval every time
    assert stats.paired_bootstrap(method, base) == r


def test_paired_bootstrap_edge_cases():
    r = stats.paired_bootstrap([3.0, 4.0, 5.0, 6.0, 7.0], [1.0, 2.0, 3.0, 4.0, 5.0])  # every difference is 2
    assert (r["mean"], r["low"], r["high"]) == (2.0, 2.0, 2.0)
    # below MIN_PAIRS_INTERVAL the mean comes alone, however clear the sign: no interval, not significant
    few = stats.MIN_PAIRS_INTERVAL - 1
    r = stats.paired_bootstrap([10.0 + i for i in range(few)], [0.0] * few)
    assert r["n"] == few and r["mean"] == pytest.approx(10.0 + (few - 1) / 2) and math.isnan(r["low"]) and math.isnan(r["high"])
    assert not stats.excludes_zero(r)
    r = stats.paired_bootstrap([1.0, math.nan], [0.0, 1.0])  # one finite pair: no interval
    assert r["n"] == 1 and r["mean"] == 1.0 and math.isnan(r["low"])
    assert math.isnan(stats.paired_bootstrap([], [])["mean"])
    rng = np.random.default_rng(2)
    noise = rng.normal(0.0, 1.0, 30)
    r = stats.paired_bootstrap(noise, np.zeros(30))
    assert r["low"] < 0.0 < r["high"] or abs(noise.mean()) > 0.3
    assert not stats.excludes_zero({"low": -1.0, "high": 2.0}) and stats.excludes_zero({"low": 0.5, "high": 2.0})


def _row(site, map_seed, seed, method, reached, cost, dist=100.0):
    return dict(scenario=site, map_seed=map_seed, seed=seed, method=method, reached=reached, stuck=1 - reached,
                true_cost=cost, distance_m=dist, outcome="reached" if reached else "stuck", set="report",
                perceived_cost=cost, collisions=0, time_s=1.0, replans=0, cycle_p95_ms=1.0, cycle_p50_ms=1.0,
                wall_s=1.0, map_hash=f"h{map_seed}")


def test_compare_pairs_by_site_map_and_seed():
    rows = []
    for map_seed in (0, 1):
        for seed in range(10):
            rows.append(_row("a", map_seed, seed, "none", 0, 50.0 + seed + 10 * map_seed))
            # the method costs 10 more than its own pair's baseline; map 1's pairs differ from map 0's
            rows.append(_row("a", map_seed, seed, "krr_nerf", 1, 60.0 + seed + 10 * map_seed, 150.0))
    rows.append(_row("a", 0, 99, "krr_nerf", 1, 1e6))  # no partner: not in any pair
    c = stats.compare(rows, "krr_nerf", "none", group="a")
    assert c.n_pairs == 20 and (c.mcnemar_b, c.mcnemar_c) == (20, 0)
    assert c.reached_p == pytest.approx(2 / 2**20)
    assert (c.true_cost["mean"], c.true_cost["low"], c.true_cost["high"]) == (10.0, 10.0, 10.0)
    assert c.distance_m["mean"] == 50.0 and math.isnan(c.true_cost_reached["mean"])  # never both reached
    assert c.significant == ["reached", "true_cost", "distance_m"]
    assert stats.compare(rows, "krr_nerf", "oracle") is None


def test_runs_on_two_builds_of_one_map_seed_never_pair():
    """A map rebuilt on another host can differ (its hash): its runs are other units."""
    rows = [{**_row("a", 0, seed, "none", 0, 50.0), "map_hash": "aaaa"} for seed in range(3)]
    rows += [{**_row("a", 0, seed, "krr_nerf", 1, 60.0), "map_hash": "bbbb"} for seed in range(3)]
    assert stats.compare(rows, "krr_nerf", "none", group="a") is None
    rows += [{**_row("a", 0, 0, "krr_nerf", 1, 55.0), "map_hash": "aaaa"}]  # replaces seed 0 on the same build
    c = stats.compare(rows, "krr_nerf", "none", group="a")
    assert c.n_pairs == 1 and c.true_cost["mean"] == 5.0


def test_table_shows_intervals_p_values_and_significance():
    rows = []
    for seed in range(12):
        rows.append(_row("a", 0, seed, "none", int(seed < 2), 100.0))
        rows.append(_row("a", 0, seed, "krr_nerf", int(seed < 11), 100.0 + (seed % 3 - 1)))
        rows.append(_row("b", 0, seed, "none", 1, 50.0))
        rows.append(_row("b", 0, seed, "krr_nerf", 1, 40.0 + seed % 2))
    rows.append(dict(_row("a", 0, 12, "krr_nerf", 0, math.nan), outcome="failed"))
    table = aggregate(rows)
    a = next(e for e in table if e["scenario"] == "a" and e["method"] == "krr_nerf")
    assert (a["n"], a["reached"], a["failed"]) == (12, 11, 1)
    assert (a["success_ci_low"], a["success_ci_high"]) == pytest.approx(stats.wilson_interval(11, 12))
    comps = compare_table(rows)
    groups = {(c["group"], c["method"], c["baseline"]) for c in comps}
    assert groups == {("a", "krr_nerf", "none"), ("b", "krr_nerf", "none"), ("all report sites", "krr_nerf", "none")}
    ca = next(c for c in comps if c["group"] == "a")
    assert ca["reached_p"] == pytest.approx(2 / 2**9) and "reached" in ca["significant"]
    assert "true_cost" not in ca["significant"]  # -1/0/+1 around zero
    cb = next(c for c in comps if c["group"] == "b")
    assert "true_cost" in cb["significant"] and "reached" not in cb["significant"] and cb["reached_p"] == 1.0
    md = markdown_table(table, comps)
    assert "| a | krr_nerf | 12 | 92% | 8% | 65-99% | 1 | 1 |" in md
    # a method that never reached the goal has n/a, not nan, in the "reached" columns
    never = markdown_table(aggregate([_row("c", 0, s, "none", 0, 10.0) for s in range(3)]))
    assert never.rstrip().endswith("| n/a | n/a | n/a | n/a |") and "nan" not in never
    assert "| b | krr_nerf | none | 12 | 12 / 12 | 1 | -9.50 [" in md
    assert f"| a | krr_nerf | none | 12 | 11 / 2 | {2 / 2**9:.3g} |" in md
    # both reached on 2 pairs in a: the mean and its count, no interval; in b on all 12, with the count
    assert "| -0.50 (n=2) | reached |" in md
    assert "| -9.50 [" in md.split("| b | krr_nerf | none |")[1] and "(n=12) | true_cost" in md


def test_every_method_against_both_baselines_once():
    rows = [_row("a", 0, s, m, 1, float(s)) for s in range(3) for m in ("none", "krr_nerf", "krr_position", "oracle")]
    pairs = [(c.method, c.baseline) for c in stats.comparisons(rows)]
    assert sorted(pairs) == sorted([("krr_nerf", "none"), ("krr_position", "none"), ("oracle", "none"),
                                    ("krr_nerf", "krr_position"), ("oracle", "krr_position")])


def test_across_specs_pairs_each_method_with_itself_on_the_same_units():
    from nerf_nav.experiment.compare import across_specs

    def row(method, seed, reached, cost, site="s"):
        return {"scenario": site, "method": method, "seed": seed, "map_seed": 0, "reached": reached,
                "outcome": "reached" if reached else "stuck", "true_cost": cost, "distance_m": 100.0 + cost}

    a = [row("krr_nerf", k, 0, 30.0 + k) for k in range(8)] + [row("none", k, 0, 20.0) for k in range(8)]
    b = [row("krr_nerf", k, 1, 10.0 + k) for k in range(8)] + [row("oracle", k, 1, 5.0) for k in range(8)]
    out = across_specs(a, b, "(perception)")
    assert [(c["method"], c["baseline"]) for c in out] == [("krr_nerf (perception)", "krr_nerf")]  # only shared
    c = out[0]
    assert c["n_pairs"] == 8 and (c["reached_method"], c["reached_baseline"]) == (8, 0)
    assert c["mcnemar_b"] == 8 and c["reached_p"] < 0.01
    assert abs(c["true_cost"]["mean"] + 20.0) < 1e-9 and "true_cost" in c["significant"]


def test_against_baseline_pairs_each_pilot_method_with_the_other_specs_baseline_on_the_same_map_build():
    from nerf_nav.experiment.compare import against_baseline

    def row(method, seed, cost, map_hash="aaaa"):
        return {"scenario": "s", "method": method, "seed": seed, "map_seed": 0, "map_hash": map_hash, "reached": 1,
                "outcome": "reached", "true_cost": cost, "distance_m": 100.0}

    a = [row("none", k, 50.0) for k in range(6)] + [row("krr_nerf", k, 1.0) for k in range(6)]
    a += [row("none", 6, 500.0, map_hash="bbbb")]  # another build of map 0: must not pair
    b = [row("krr_nerf", k, 20.0 + k) for k in range(7)] + [row("krr_position", k, 40.0) for k in range(3)]
    out = against_baseline(a, b, "(profile)")
    assert [(c["method"], c["baseline"], c["n_pairs"]) for c in out] == [
        ("krr_nerf (profile)", "none", 6), ("krr_position (profile)", "none", 3)]
    assert abs(out[0]["true_cost"]["mean"] - (22.5 - 50.0)) < 1e-9 and "true_cost" in out[0]["significant"]
