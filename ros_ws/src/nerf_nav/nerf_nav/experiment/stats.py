"""Statistics of an experiment's runs (no rclpy): intervals and paired tests from scipy.stats.

* reached rates: Wilson 95 % score intervals (`scipy.stats.binomtest(...).proportion_ci`);
* a method against a baseline, over the (site, map, seed) triples both ran:
  - reached counts: McNemar's exact test, i.e. a two-sided binomial test (p = 1/2) on the
    discordant pairs (`scipy.stats.binomtest`);
  - true cost and distance: the mean paired difference (method - baseline) with a seeded
    BCa bootstrap interval (`scipy.stats.bootstrap(..., paired=True)`), so each resample
    keeps a run together with its partner;
  An interval needs at least MIN_PAIRS_INTERVAL pairs (see there); fewer pairs give the
  mean alone;
* a difference is significant when its p < alpha (reached) or its interval excludes 0.
No correction for the number of comparisons is applied; the table says so.
"""
from __future__ import annotations

import math
import warnings
from dataclasses import asdict, dataclass

import numpy as np
from scipy import stats

CONFIDENCE = 0.95
ALPHA = 0.05
N_RESAMPLES = 9999
#: Seed of every bootstrap, so the table is reproducible from runs.csv.
BOOTSTRAP_SEED = 20261215
#: The fewest pairs a bootstrap interval is computed from. n pairs have C(2n-1, n) distinct
#: resamples (so at most that many distinct means): 3, 10 and 35 for n = 2-4, too few for
#: 2.5 % tails that are not simply the extreme resamples (the interval would be about the
#: sample's range and read as significant); 126 at n = 5.
MIN_PAIRS_INTERVAL = 5
#: Paired metrics: (row key, label). `*_reached` = only the pairs where both runs reached the goal.
DIFF_METRICS = ("true_cost", "distance_m")


def pair_key(row: dict) -> tuple:
    """The unit a method and its baseline share: (site, map seed, map hash, run seed). The hash is
    part of it so that runs on two builds of one map seed (another host's build) never pair."""
    map_seed, map_hash = row.get("map_seed"), row.get("map_hash")
    return (row["scenario"], "" if map_seed in (None, "") else str(map_seed),
            "" if map_hash in (None, "") else str(map_hash), int(row["seed"]))


def wilson_interval(k: int, n: int, confidence: float = CONFIDENCE) -> tuple[float, float]:
    """Wilson score interval of k successes in n trials ((nan, nan) for n = 0)."""
    if n <= 0:
        return (math.nan, math.nan)
    ci = stats.binomtest(int(k), int(n)).proportion_ci(confidence_level=confidence, method="wilson")
    return (float(ci.low), float(ci.high))


def mcnemar_exact(method_reached: list[int], base_reached: list[int]) -> dict:
    """McNemar's exact test on paired 0/1 outcomes.

    Returns b (method reached, baseline not), c (baseline reached, method not) and the
    two-sided p of b ~ Binomial(b + c, 1/2); p = 1 when no pair is discordant.
    """
    m = np.asarray(method_reached, dtype=int)
    base = np.asarray(base_reached, dtype=int)
    if m.shape != base.shape:
        raise ValueError("paired outcomes must have the same length")
    b = int(np.sum((m == 1) & (base == 0)))
    c = int(np.sum((m == 0) & (base == 1)))
    p = float(stats.binomtest(b, b + c, 0.5).pvalue) if b + c else 1.0
    return {"b": b, "c": c, "p": p}


def _num(value) -> float:
    return math.nan if value in (None, "") else float(value)


def _mean_diff(x, y, axis=-1):
    return np.mean(x - y, axis=axis)


def paired_bootstrap(x: list[float], y: list[float], confidence: float = CONFIDENCE,
                     n_resamples: int = N_RESAMPLES, seed: int = BOOTSTRAP_SEED) -> dict:
    """Mean of x - y over pairs and its bootstrap interval (pairs resampled together).

    Pairs with a non-finite value are dropped. n < MIN_PAIRS_INTERVAL: the mean only (interval
    nan). All differences equal: the interval is that value (the bootstrap distribution is a point).
    """
    x = np.asarray(x, dtype=float)
    y = np.asarray(y, dtype=float)
    if x.shape != y.shape:
        raise ValueError("paired samples must have the same length")
    ok = np.isfinite(x) & np.isfinite(y)
    x, y = x[ok], y[ok]
    n = int(x.size)
    out = {"n": n, "mean": math.nan, "low": math.nan, "high": math.nan}
    if n == 0:
        return out
    d = x - y
    out["mean"] = float(d.mean())
    if n < MIN_PAIRS_INTERVAL:
        return out
    if np.ptp(d) == 0.0:
        out["low"] = out["high"] = float(d[0])
        return out
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", stats.DegenerateDataWarning)
        res = stats.bootstrap((x, y), _mean_diff, paired=True, vectorized=True, n_resamples=n_resamples,
                              confidence_level=confidence, method="BCa", rng=np.random.default_rng(seed))
    low, high = float(res.confidence_interval.low), float(res.confidence_interval.high)
    if not (math.isfinite(low) and math.isfinite(high)):  # BCa undefined (e.g. one outlier pair): percentile
        res = stats.bootstrap((x, y), _mean_diff, paired=True, vectorized=True, n_resamples=n_resamples,
                              confidence_level=confidence, method="percentile", rng=np.random.default_rng(seed))
        low, high = float(res.confidence_interval.low), float(res.confidence_interval.high)
    out["low"], out["high"] = low, high
    return out


def excludes_zero(interval: dict) -> bool:
    return bool(math.isfinite(interval["low"]) and math.isfinite(interval["high"])
                and (interval["low"] > 0.0 or interval["high"] < 0.0))


@dataclass
class Comparison:
    """A method against a baseline over their shared (site, map, seed) pairs in one group."""

    group: str
    method: str
    baseline: str
    n_pairs: int
    reached_method: int
    reached_baseline: int
    mcnemar_b: int
    mcnemar_c: int
    reached_p: float
    true_cost: dict
    distance_m: dict
    true_cost_reached: dict
    significant: list[str]

    def as_dict(self) -> dict:
        return asdict(self)


def compare(rows: list[dict], method: str, baseline: str, group: str = "", alpha: float = ALPHA) -> Comparison | None:
    """`method` vs `baseline` over the pairs present for both (None if there are none)."""
    by_method: dict[str, dict[tuple, dict]] = {method: {}, baseline: {}}
    for row in rows:
        if row["method"] in by_method:
            by_method[row["method"]][pair_key(row)] = row
    keys = sorted(set(by_method[method]) & set(by_method[baseline]))
    if not keys:
        return None
    a = [by_method[method][k] for k in keys]
    b = [by_method[baseline][k] for k in keys]
    mc = mcnemar_exact([int(r["reached"]) for r in a], [int(r["reached"]) for r in b])
    diffs = {m: paired_bootstrap([_num(r.get(m)) for r in a], [_num(r.get(m)) for r in b]) for m in DIFF_METRICS}
    both = [i for i, (ra, rb) in enumerate(zip(a, b)) if int(ra["reached"]) and int(rb["reached"])]
    diffs["true_cost_reached"] = paired_bootstrap([_num(a[i].get("true_cost")) for i in both],
                                                  [_num(b[i].get("true_cost")) for i in both])
    significant = (["reached"] if mc["p"] < alpha else []) + [m for m in ("true_cost", "distance_m",
                                                                          "true_cost_reached")
                                                              if excludes_zero(diffs[m])]
    return Comparison(group=group, method=method, baseline=baseline, n_pairs=len(keys),
                      reached_method=sum(int(r["reached"]) for r in a),
                      reached_baseline=sum(int(r["reached"]) for r in b),
                      mcnemar_b=mc["b"], mcnemar_c=mc["c"], reached_p=mc["p"],
                      true_cost=diffs["true_cost"], distance_m=diffs["distance_m"],
                      true_cost_reached=diffs["true_cost_reached"], significant=significant)


def comparisons(rows: list[dict], baselines: tuple[str, ...] = ("none", "krr_position"),
                groups: dict[str, list[dict]] | None = None) -> list[Comparison]:
    """Every method against every baseline present, per group (default: per site); a pair
    of baselines is compared once."""
    if groups is None:
        groups = {}
        for row in rows:
            groups.setdefault(row["scenario"], []).append(row)
    out = []
    for name, members in groups.items():
        methods = sorted({r["method"] for r in members})
        done: set[frozenset] = set()
        for baseline in baselines:
            if baseline not in methods:
                continue
            for method in methods:
                if method == baseline or frozenset((method, baseline)) in done:
                    continue  # krr_position vs none is shown; none vs krr_position would mirror it
                done.add(frozenset((method, baseline)))
                c = compare(members, method, baseline, group=name)
                if c is not None:
                    out.append(c)
    return out
