"""Triangulated surface points and the elevation prior they feed (nerf/points.py, train.py)."""
from __future__ import annotations

import dataclasses

import numpy as np
import pytest
import torch

from nerf_nav.errors import ConfigError, InputError
from nerf_nav.nerf import train as train_mod
from nerf_nav.nerf.capture import load_capture
from nerf_nav.nerf.points import (PointsConfig, _fundamental, _project, _projection, sampson_px, select_pairs,
                                  surface_points)
from nerf_nav.nerf.train import TrainConfig, fit, prior_points
from support.nerf_synthetic import SMALL_MODEL, SyntheticConfig, write_synthetic_capture


@pytest.fixture(scope="module")
def textured(tmp_path_factory):
    """A rock/crater terrain seen by 24 views of 160 x 120 px (enough pixels for SIFT)."""
    out = tmp_path_factory.mktemp("points_capture")
    cfg = SyntheticConfig(size_x_m=40.0, size_y_m=30.0, n_images=24, width=160, height=120, n_rocks=60,
                          altitudes_m=(12.0, 18.0), test_every=4, seed=3)
    terrain = write_synthetic_capture(out, cfg)
    return load_capture(out, with_depth=False), terrain


def _true_height(terrain, xy: np.ndarray) -> np.ndarray:
    h, _ = terrain.sample(torch.from_numpy(xy))
    return h.numpy()


def test_points_lie_on_the_true_surface(textured):
    cap, terrain = textured
    pts = surface_points(cap)
    assert len(pts) >= 100, pts.stats
    assert pts.stats["n_points"] == len(pts)
    err = pts.xyz[:, 2] - _true_height(terrain, pts.xyz[:, :2])
    assert np.median(np.abs(err)) < 0.15, np.median(np.abs(err))  # 0.06 here; the median sigma_z is 0.2 m
    assert np.mean(np.abs(err) <= 3 * pts.sigma_z) > 0.8
    assert (pts.sigma_z >= PointsConfig().min_sigma_m).all()


def test_only_training_views_are_used(textured):
    cap, _ = textured
    train = set(cap.indices("train").tolist())
    pts = surface_points(cap)
    assert set(np.unique(pts.views).tolist()) <= train
    pairs = select_pairs(cap, cap.indices("train"), PointsConfig())
    assert pairs and all(i < j and i in train and j in train for i, j in pairs)
    assert pairs == sorted(set(pairs))


def test_sampson_distance_of_the_known_geometry(textured):
    cap, _ = textured
    kmat = cap.intrinsic_matrix()
    i, j = select_pairs(cap, cap.indices("train"), PointsConfig())[0]
    cam1, cam2 = _projection(kmat, cap.c2w[i]), _projection(kmat, cap.c2w[j])
    rng = np.random.default_rng(0)
    world = np.column_stack([rng.uniform(-5, 5, 50), rng.uniform(-5, 5, 50), rng.uniform(-0.5, 0.5, 50)])
    x1, z1 = _project(kmat, cam1[1], cam1[2], world)
    x2, z2 = _project(kmat, cam2[1], cam2[2], world)
    assert (z1 > 0).all() and (z2 > 0).all()
    f = _fundamental(kmat, cam1, cam2)
    assert np.max(sampson_px(f, x1, x2)) < 1e-6
    # a 3 px shift across the epipolar line of each point is seen
    line = np.hstack([x1, np.ones((50, 1))]) @ f.T
    normal = line[:, :2] / np.linalg.norm(line[:, :2], axis=1, keepdims=True)
    np.testing.assert_allclose(sampson_px(f, x1, x2 + 3 * normal), 3 / np.sqrt(2), rtol=0.35)


def test_bad_input_raises(textured):
    cap, _ = textured
    with pytest.raises(InputError, match="at least two views"):
        surface_points(cap, indices=np.array([0]))
    with pytest.raises(ConfigError, match="ratio_test"):
        PointsConfig(ratio_test=1.5)
    with pytest.raises(ConfigError, match="point_prior_weight"):
        TrainConfig(point_prior_weight=-1.0)


def test_prior_off_leaves_the_build_record_as_before():
    """With the weight 0 the prior's fields stay out of the build record and the checkpoint key."""
    d = TrainConfig().to_dict()
    assert not set(train_mod.PRIOR_FIELDS) & set(d)
    assert TrainConfig.from_dict(d) == TrainConfig()
    on = TrainConfig(point_prior_weight=0.01, points=PointsConfig(ratio_test=0.6))
    assert on.to_dict()["points"]["ratio_test"] == 0.6 and TrainConfig.from_dict(on.to_dict()) == on


def test_resume_with_the_prior_is_exact(textured, tmp_path):
    cap, _ = textured
    cfg = TrainConfig(model=SMALL_MODEL, n_steps=8, rays_per_step=128, checkpoint_every=4, device="cpu", seed=1,
                      threads=1, point_prior_weight=0.01, point_batch=64)
    ckpt = tmp_path / "run.ckpt"
    full, _ = fit(cap, cfg, ckpt, resume=False, progress=False)
    resumed, m = fit(cap, cfg, ckpt, resume=True, progress=False)
    assert m["steps"] == 8
    for a, b in zip(full.state_dict().values(), resumed.state_dict().values()):
        torch.testing.assert_close(a, b)


def test_distorted_capture_is_refused(textured):
    cap, _ = textured
    with pytest.raises(InputError, match="distortion"):
        surface_points(dataclasses.replace(cap, distortion=np.array([0.1, 0.0, 0.0, 0.0])))


def test_default_training_triangulates_nothing(textured, monkeypatch):
    """The colour-only default build never calls the triangulation (its maps stay as they were)."""
    cap, _ = textured

    def boom(*a, **k):
        raise AssertionError("surface_points called with the prior off")

    monkeypatch.setattr(train_mod, "surface_points", boom)
    cfg = TrainConfig(model=SMALL_MODEL, n_steps=3, rays_per_step=128, checkpoint_every=0, device="cpu", threads=1)
    _, metrics = fit(cap, cfg, progress=False)
    assert "points" not in metrics


def test_prior_pulls_the_elevation_to_the_points(textured):
    cap, terrain = textured
    # start the elevation about 1 m off: widen the z range downwards (on a copy: the fixture is shared)
    cap = dataclasses.replace(cap, aabb=cap.aabb + np.array([[0, 0, -2.0], [0, 0, 0.0]]))
    errors = {}
    for w in (0.0, 0.05):
        cfg = TrainConfig(model=SMALL_MODEL, n_steps=40, rays_per_step=512, sharpness_end=10.0, checkpoint_every=0,
                          device="cpu", seed=0, threads=1, point_prior_weight=w, point_batch=512)
        model, metrics = fit(cap, cfg, progress=False)
        pts = surface_points(cap)
        with torch.no_grad():
            h = model.height(torch.as_tensor(pts.xyz[:, :2], dtype=torch.float32)).numpy()
        errors[w] = float(np.median(np.abs(h - _true_height(terrain, pts.xyz[:, :2]))))
        if w > 0:
            assert metrics["points"]["n_points"] == len(pts)
            assert metrics["points"]["median_abs_residual_m"] >= 0
    assert errors[0.05] < 0.5 * errors[0.0], errors


def test_points_from_a_sharper_capture_of_the_same_poses(textured, tmp_path):
    cap, _ = textured
    sharp_dir = tmp_path / "sharp"
    write_synthetic_capture(sharp_dir, SyntheticConfig(size_x_m=40.0, size_y_m=30.0, n_images=24, width=320, height=240,
                                                       n_rocks=60, altitudes_m=(12.0, 18.0), test_every=4, seed=3))
    sharp = load_capture(sharp_dir, with_depth=False)
    cfg = TrainConfig(model=SMALL_MODEL, n_steps=3, rays_per_step=128, checkpoint_every=0, device="cpu", threads=1,
                      point_prior_weight=0.01, point_batch=64)
    _, metrics = fit(cap, cfg, progress=False, points=prior_points(cap, cfg, sharp))
    assert metrics["points"]["capture_hash"] == sharp.meta["capture_hash"] != cap.meta["capture_hash"]
    assert metrics["points"]["n_points"] == len(surface_points(sharp))
    assert metrics["points"]["n_points"] != len(surface_points(cap))


def test_points_capture_must_share_the_poses(textured, terrain_capture_dir, tmp_path):
    cap, _ = textured
    other = load_capture(terrain_capture_dir, with_depth=False)
    cfg = TrainConfig(model=SMALL_MODEL, n_steps=2, rays_per_step=64, checkpoint_every=0, device="cpu", threads=1,
                      point_prior_weight=0.01)
    with pytest.raises(ConfigError, match="poses and split"):
        prior_points(cap, cfg, other)  # another frame count
    moved = cap.c2w.copy()
    moved[:, 0, 3] += 0.5
    with pytest.raises(ConfigError, match="poses and split"):
        prior_points(cap, cfg, dataclasses.replace(cap, c2w=moved))  # same frames, moved
    with pytest.raises(ConfigError, match="bounds"):
        prior_points(cap, cfg, dataclasses.replace(cap, aabb=cap.aabb + 1.0))
    with pytest.raises(ConfigError, match="prior is off"):
        train_mod.train_nerf(terrain_capture_dir, TrainConfig(model=SMALL_MODEL, n_steps=1), tmp_path / "m.nerfmap",
                             progress=False, points_capture_dir=terrain_capture_dir)
