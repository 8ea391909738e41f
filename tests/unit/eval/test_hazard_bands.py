"""Field vs outside AUC within bands of the capture's ring coordinate (nerf_nav.eval.hazard.band_aucs)."""
from __future__ import annotations

import numpy as np
import pytest

from nerf_nav.eval.hazard import band_aucs


def _site(rng):
    """A 100 x 100 raster: the capture's detail falls off with rho; a field spans two bands."""
    yy, xx = np.mgrid[0:100, 0:100]
    rho = np.hypot(xx - 50, yy - 50) / 50.0
    field = (xx >= 45) & (xx < 55) & (rho < 0.4)
    detail = np.where(rho < 0.2, 3.0, 1.0)  # the low rings' detail: everything rougher near the middle
    return rho, field, detail


def test_a_feature_that_follows_the_capture_separates_only_over_all_cells():
    rng = np.random.default_rng(0)
    rho, field, detail = _site(rng)
    capture_only = detail * rng.uniform(0.9, 1.1, rho.shape)  # no field signal at all
    r = band_aucs({"capture": capture_only}, field, rho, edges=(0.0, 0.2, 0.4, 1.5))
    assert [b["lo"] for b in r["bands"]] == [0.0, 0.2]  # the band 0.4-1.5 holds no field cell
    assert all(abs(b["auc"]["capture"] - 0.5) < 0.1 for b in r["bands"])
    assert r["matched"]["capture"] == pytest.approx(0.5, abs=0.1)
    from nerf_nav.eval.perception import auc
    assert auc(capture_only[field], capture_only[~field]) > 0.65  # over all cells it looks like a field feature


def test_a_feature_that_follows_the_field_separates_in_every_band():
    rng = np.random.default_rng(1)
    rho, field, detail = _site(rng)
    rough = detail * rng.uniform(0.9, 1.1, rho.shape) * np.where(field, 1.5, 1.0)
    r = band_aucs({"rough": rough}, field, rho, edges=(0.0, 0.2, 0.4, 1.5))
    assert all(b["auc"]["rough"] > 0.95 for b in r["bands"])
    assert r["matched"]["rough"] > 0.95
    b0 = r["bands"][0]
    assert b0["median_field"]["rough"] / b0["median_other"]["rough"] == pytest.approx(1.5, rel=0.05)
    # the weights are the bands' field cells
    n = np.array([b["n_field"] for b in r["bands"]], float)
    assert r["matched"]["rough"] == pytest.approx(np.dot(n, [b["auc"]["rough"] for b in r["bands"]]) / n.sum(), abs=1e-3)


def test_sparse_bands_are_left_out_and_shapes_are_checked():
    rho, field, detail = _site(np.random.default_rng(2))
    r = band_aucs({"x": detail}, field, rho, edges=(0.0, 0.2, 0.4, 1.5), min_cells=10 ** 6)
    assert r["bands"] == [] and r["matched"] == {"x": None}
    with pytest.raises(ValueError):
        band_aucs({"x": detail[:50]}, field, rho)


def test_matched_counts_only_the_field_cells_of_the_kept_bands():
    rho, field, detail = _site(np.random.default_rng(3))
    r = band_aucs({"x": detail + np.random.default_rng(4).normal(0, 0.1, rho.shape)}, field, rho,
                  edges=(0.0, 0.2, 0.4, 1.5))
    assert r["n_field_matched"] == sum(b["n_field"] for b in r["bands"]) == int(field[rho < 0.4].sum())
    r = band_aucs({"x": np.full(rho.shape, np.nan)}, field, rho, edges=(0.0, 0.2, 0.4, 1.5))
    assert r["bands"] == [] and r["n_field_matched"] == 0  # no finite values: no band, no NaN in the file
