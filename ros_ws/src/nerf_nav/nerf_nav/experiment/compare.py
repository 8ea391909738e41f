"""Two experiments on the same sites, maps and seeds, compared method by method (no rclpy).

A spec with parameter overrides (e.g. config/experiments/perception.yaml) runs the same
(site, map seed, run seed) units as the default spec. `across_specs` pairs each method's
runs in experiment B with the same method's runs in experiment A on those units, and
compares them with the experiment's own statistics (`stats.compare`: McNemar's exact p
for reached counts, seeded paired bootstrap intervals for cost and distance).
"""
from __future__ import annotations

from nerf_nav.experiment import stats
from nerf_nav.experiment.aggregate import terminal


def across_specs(rows_a: list[dict], rows_b: list[dict], label_b: str) -> list[dict]:
    """Per site, every method present in both: B's runs (method "<m> <label_b>") against A's."""
    a, b = terminal(rows_a), terminal(rows_b)
    out = []
    for site in sorted({r["scenario"] for r in b}):
        methods = sorted({r["method"] for r in b if r["scenario"] == site}
                         & {r["method"] for r in a if r["scenario"] == site})
        for method in methods:
            tagged = f"{method} {label_b}"
            members = [r for r in a if r["scenario"] == site and r["method"] == method]
            members += [{**r, "method": tagged} for r in b if r["scenario"] == site and r["method"] == method]
            c = stats.compare(members, tagged, method, group=site)
            if c is not None:
                out.append(c.as_dict())
    sites = sorted({r["scenario"] for r in b})
    if len(sites) > 1:  # pooled over the sites (pairs stay within a site, map and seed)
        for method in sorted({r["method"] for r in b} & {r["method"] for r in a}):
            members = [r for r in a if r["method"] == method and r["scenario"] in sites]
            members += [{**r, "method": f"{method} {label_b}"} for r in b if r["method"] == method]
            c = stats.compare(members, f"{method} {label_b}", method, group="all these sites")
            if c is not None:
                out.append(c.as_dict())
    return out


def against_baseline(rows_a: list[dict], rows_b: list[dict], label_b: str, baseline: str = "none") -> list[dict]:
    """Per site, each of B's methods (as "<m> <label_b>") against A's `baseline` runs on the same (site,
    map seed, map hash, seed): a pilot that did not run the baseline itself, read against another spec's."""
    a, b = terminal(rows_a), terminal(rows_b)
    out = []
    for site in sorted({r["scenario"] for r in b}):
        base = [r for r in a if r["scenario"] == site and r["method"] == baseline]
        for method in sorted({r["method"] for r in b if r["scenario"] == site}):
            tagged = f"{method} {label_b}"
            members = base + [{**r, "method": tagged} for r in b if r["scenario"] == site and r["method"] == method]
            c = stats.compare(members, tagged, baseline, group=site)
            if c is not None:
                out.append(c.as_dict())
    return out
