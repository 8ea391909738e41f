"""Core hygiene and the metric helpers."""
from __future__ import annotations

import dataclasses
import subprocess
import sys

import numpy as np
import pytest
import torch

from nerf_nav.errors import InputError
from nerf_nav.nerf.capture import load_capture
from nerf_nav.nerf.evaluate import psnr, ssim
from nerf_nav.nerf.model import ModelConfig, TerrainField, level_shapes, select_device


def test_core_does_not_import_rclpy():
    code = (
        "import sys\n"
        "import nerf_nav.nerf.model, nerf_nav.nerf.train, nerf_nav.nerf.map, nerf_nav.nerf.evaluate\n"
        "import nerf_nav.nerf.capture\n"
        "assert 'rclpy' not in sys.modules, 'rclpy imported by the NeRF core'\n"
    )
    subprocess.run([sys.executable, "-c", code], check=True, timeout=60)


def test_psnr_and_ssim_known_values():
    rng = np.random.default_rng(0)
    gt = rng.uniform(0.2, 0.8, (32, 32, 3))
    # a uniform error of 0.1 -> MSE 0.01 -> PSNR 20 dB
    assert psnr(gt + 0.1, gt) == pytest.approx(20.0, abs=1e-9)
    assert ssim(gt, gt) == pytest.approx(1.0, abs=1e-6)
    assert ssim(np.clip(gt + rng.normal(0, 0.1, gt.shape), 0, 1), gt) < 0.9


def test_select_device_cpu():
    assert select_device("cpu").type == "cpu"
    expected = "cuda" if torch.cuda.is_available() else "cpu"
    assert select_device().type == expected


def test_level_shapes_respect_budget():
    shapes = level_shapes(600.0, 300.0, 0.1, 8, 1_000_000, 3)
    assert sum(a * b for a, b in shapes) * 3 <= 1_000_000
    assert shapes[0][1] > shapes[-1][1]  # finest first


def test_far_field_levels_cover_margin():
    aabb = np.array([[0.0, 0.0, -1.0], [40.0, 20.0, 1.0]])
    field = TerrainField(aabb, ModelConfig(outer_margin_m=100.0, outer_cell_m=4.0, outer_levels=2,
                                           color_cell_m=1.0, height_cell_m=1.0))
    assert 1 in field.color_bounds and 0 in field.color_bounds
    inside = field.inside_xy(torch.tensor([[-90.0, 110.0], [20.0, 10.0], [-110.0, 0.0]]))
    assert inside.tolist() == [True, True, False]
    # a ray from far outside the AABB meets the (flat, initial) far-field terrain
    o = torch.tensor([[-80.0, 10.0, 20.0]])
    d = torch.tensor([[0.3, 0.0, -1.0]])
    with torch.no_grad():
        out = field.render_rays(o, d, sharpness=50.0)
    assert bool(out.hit[0]) and float(out.depth[0]) == pytest.approx(20.0, abs=0.1)


def test_detail_patch_adds_finer_levels_only_over_the_centre(tmp_path):
    aabb = np.array([[0.0, 0.0, -1.0], [40.0, 20.0, 1.0]])
    plain_cfg = ModelConfig(outer_margin_m=20.0, color_cell_m=1.0, height_cell_m=1.0)
    plain = TerrainField(aabb, plain_cfg)
    field = TerrainField(aabb, dataclasses.replace(plain_cfg, detail_fraction=0.5, detail_color_cell_m=0.25,
                                                   detail_height_cell_m=0.5))
    # one extra level of each, on the patch bounds (index 2), finest last; the footprint keeps the far field's
    assert len(field.color_grids) == len(plain.color_grids) + 1 and field.color_bounds[-1] == 2
    assert len(field.height_grids) == len(plain.height_grids) + 1 and field.height_bounds[-1] == 2
    assert field.finest_color_cell_m == pytest.approx(0.25) and field.finest_height_cell_m == pytest.approx(0.5)
    np.testing.assert_allclose(field.bounds[2].numpy(), [[10.0, 5.0], [30.0, 15.0]])
    assert field.inside_xy(torch.tensor([[-15.0, 30.0]])).tolist() == [True]
    # the patch's level moves the surface inside the patch and nowhere outside it
    with torch.no_grad():
        field.height_grids[-1].fill_(0.7)
        field.color_grids[-1].fill_(2.0)
        xy = torch.tensor([[20.0, 10.0], [12.0, 6.0], [5.0, 10.0], [35.0, 2.0]])
        h, c = field.height(xy), field.color(xy)
    np.testing.assert_allclose(h.numpy(), [0.7, 0.7, 0.0, 0.0], atol=1e-6)
    assert bool((c[:2] > 0.8).all()) and np.allclose(c[2:].numpy(), 0.5)
    # the default (no patch) is the model as before
    assert TerrainField(aabb, plain_cfg).n_params() == plain.n_params() < field.n_params()
    with pytest.raises(Exception, match="detail_fraction"):
        ModelConfig(detail_fraction=1.5)


def test_load_capture_errors(tmp_path):
    with pytest.raises(InputError, match="transforms.json"):
        load_capture(tmp_path)


def test_umeyama_recovers_similarity():
    from scipy.spatial.transform import Rotation

    from nerf_nav.nerf.sfm import umeyama

    rng = np.random.default_rng(0)
    src = rng.normal(size=(20, 3))
    r = Rotation.from_euler("xyz", [0.3, -0.2, 1.1]).as_matrix()
    dst = 2.5 * src @ r.T + np.array([10.0, -4.0, 50.0])
    s, r_est, t = umeyama(src, dst)
    assert s == pytest.approx(2.5)
    np.testing.assert_allclose(r_est, r, atol=1e-9)
    np.testing.assert_allclose(s * src @ r_est.T + t, dst, atol=1e-9)


def test_anti_aliasing_fades_fine_levels():
    aabb = np.array([[0.0, 0.0, -1.0], [40.0, 20.0, 1.0]])
    field = TerrainField(aabb, ModelConfig(color_cell_m=0.5, color_levels=3, height_cell_m=1.0, height_levels=2))
    with torch.no_grad():
        field.color_grids[-1].fill_(2.0)  # finest level (0.5 m): +2 logits everywhere
    xy = torch.tensor([[10.0, 10.0]])
    with torch.no_grad():
        full = float(field.color(xy)[0, 0])
        # footprint 0.25 m (< cell): finest level fully on; 4 m: off (cell <= footprint / 2)
        assert float(field.color(xy, torch.tensor([0.25]))[0, 0]) == pytest.approx(full)
        assert float(field.color(xy, torch.tensor([4.0]))[0, 0]) == pytest.approx(0.5)


def test_package_ships_no_test_only_code():
    import importlib.util

    from nerf_nav.planning import astar, krr

    for name in ("nerf_nav.nerf.synthetic", "nerf_nav.planning.synthetic"):
        assert importlib.util.find_spec(name) is None, f"{name} is test support (tests/support/)"
    assert not hasattr(astar, "plan_reference") and not hasattr(krr, "dual_krr_reference")
