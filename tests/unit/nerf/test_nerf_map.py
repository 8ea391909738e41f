"""NerfMap: feature layout, bounds, rasters, top-down orientation, file round trip."""
from __future__ import annotations

import numpy as np
import pytest
import torch

from nerf_known_map import AABB, linear_color, linear_height, make_known_map
from nerf_nav.errors import InputError, MapLoadError, OutOfMapError
from nerf_nav.nerf.map import MAP_VERSION, FeatureConfig, NerfMap


def test_features_shape_and_ordering(known_map):
    rng = np.random.default_rng(0)
    xy = rng.uniform([-8, -3], [8, 3], size=(500, 2))
    phi = known_map.features(xy)
    fc = known_map.feature_config
    assert phi.shape == (500, 4 * fc.n_rays) and phi.dtype == np.float32
    # Ray 1 is the south-west one, then x (east) varies fastest: offsets of a 3x3 grid
    # over 1 m are (-1/3, 0, +1/3) m.
    offs = fc.offsets()
    np.testing.assert_allclose(offs[0], [-1 / 3, -1 / 3])
    np.testing.assert_allclose(offs[1], [0.0, -1 / 3])
    np.testing.assert_allclose(offs[3], [-1 / 3, 0.0])
    for r in range(fc.n_rays):
        p = xy + offs[r]
        np.testing.assert_allclose(phi[:, 4 * r : 4 * r + 3], linear_color(p), atol=2e-3)
        np.testing.assert_allclose(phi[:, 4 * r + 3], fc.camera_z_m - linear_height(p), atol=2e-3)


def test_features_match_volume_rendered_vertical_rays(known_map):
    """The closed-form vertical-ray features equal the general volume renderer's output."""
    rng = np.random.default_rng(1)
    xy = rng.uniform([-8, -3], [8, 3], size=(200, 2))
    phi = known_map.features(xy).reshape(200, -1, 4)
    pts = (xy[:, None] + known_map.feature_config.offsets()[None]).reshape(-1, 2)
    o = torch.from_numpy(np.c_[pts, np.full(len(pts), known_map.feature_config.camera_z_m)]).float()
    d = torch.tensor([[0.0, 0.0, -1.0]]).expand_as(o).contiguous()
    with torch.no_grad():
        out = known_map.model.render_rays(o, d, sharpness=known_map.sharpness)
    np.testing.assert_allclose(out.rgb.numpy(), phi[..., :3].reshape(-1, 3), atol=5e-3)
    np.testing.assert_allclose(out.depth.numpy(), phi[..., 3].reshape(-1), atol=2e-2)
    np.testing.assert_allclose(out.depth_threshold.numpy(), phi[..., 3].reshape(-1), atol=2e-2)
    assert bool(out.hit.all())


def test_features_outside_map_raise(known_map):
    with pytest.raises(OutOfMapError, match="outside the map"):
        known_map.features(np.array([[0.0, 0.0], [10.5, 0.0]]))
    with pytest.raises(OutOfMapError):
        known_map.features(np.array([[0.0, -5.01]]))
    with pytest.raises(InputError):
        known_map.features(np.zeros((3, 3)))
    with pytest.raises(InputError):
        known_map.features(np.array([[np.nan, 0.0]]))
    # the AABB border itself is inside
    assert known_map.features(AABB[:, :2].copy()).shape == (2, 36)


def test_top_down_row0_is_south(known_map):
    rgb, depth = known_map.render_top_down(-10.0, -5.0, 10.0, 5.0, 0.5)
    assert rgb.shape == (20, 40, 3) and depth.shape == (20, 40)
    # cell (i, j) centre: x = -10 + (j + 0.5) * 0.5, y = -5 + (i + 0.5) * 0.5
    xc, yc = -10 + 0.25, -5 + 0.25
    assert depth[0, 0] == pytest.approx(20.0 - linear_height(np.array([[xc, yc]]))[0], abs=2e-3)
    # A_Y < 0: the south (row 0) is higher, so its depth below the camera is smaller
    assert depth[0].mean() < depth[-1].mean()
    assert rgb[-1, :, 1].mean() > rgb[0, :, 1].mean()  # green logit grows northwards
    with pytest.raises(OutOfMapError):
        known_map.render_top_down(-11.0, -5.0, 10.0, 5.0, 0.5)


def test_feature_raster_layout_and_cache(known_map, tmp_path):
    phi = known_map.feature_raster(-4.0, -2.0, 4.0, 3.0, 1.0, cache_dir=tmp_path)
    assert phi.shape == (5, 8, 36)
    # row i <-> y = -2 + (i + 0.5), column j <-> x = -4 + (j + 0.5)
    ref = known_map.features(np.array([[-4 + 2.5, -2 + 1.5]]))[0]
    np.testing.assert_allclose(phi[1, 2], ref)
    files = list(tmp_path.glob(f"phi_{known_map.map_hash}_*.npy"))
    assert len(files) == 1
    np.save(files[0], phi * 0 + 7)  # a cached file is what the second call returns
    assert float(known_map.feature_raster(-4.0, -2.0, 4.0, 3.0, 1.0, cache_dir=tmp_path)[0, 0, 0]) == 7.0
    known_map.feature_raster(-4.0, -2.0, 4.0, 2.0, 1.0, cache_dir=tmp_path)
    assert len(list(tmp_path.glob("phi_*.npy"))) == 2


def test_feature_config_validation():
    from nerf_nav.errors import ConfigError

    with pytest.raises(ConfigError, match="n_rays"):
        FeatureConfig(n_rays=8)
    assert FeatureConfig(n_rays=25, patch_size_m=1.0).dim == 100


def test_save_load_round_trip(known_map, tmp_path):
    path = tmp_path / "m.nerfmap"
    known_map.save(path)
    loaded = NerfMap.load(path, device="cpu")
    assert loaded.map_hash == known_map.map_hash
    assert loaded.feature_config == known_map.feature_config
    assert loaded.metadata["scenario"] == "known"
    np.testing.assert_allclose(loaded.aabb, AABB)
    xy = np.array([[0.0, 0.0], [3.3, -2.2]])
    np.testing.assert_array_equal(loaded.features(xy), known_map.features(xy))
    assert path.stat().st_size < 1_000_000
    # a different map has a different hash
    other = make_known_map()
    with torch.no_grad():
        other.model.height_grids[0][0, 0, 0, 0] += 1.0
    assert NerfMap(other.model, 200.0).map_hash != known_map.map_hash


def test_load_missing_and_corrupt_files(known_map, tmp_path):
    with pytest.raises(MapLoadError, match="not found"):
        NerfMap.load(tmp_path / "nope.nerfmap")
    bad = tmp_path / "bad.nerfmap"
    bad.write_bytes(b"this is not a map")
    with pytest.raises(MapLoadError, match="corrupt"):
        NerfMap.load(bad)
    good = tmp_path / "good.nerfmap"
    known_map.save(good)
    truncated = tmp_path / "trunc.nerfmap"
    truncated.write_bytes(good.read_bytes()[:2000])
    with pytest.raises(MapLoadError, match="corrupt"):
        NerfMap.load(truncated)
    other = tmp_path / "other.pt"
    torch.save({"weights": torch.zeros(3)}, other)
    with pytest.raises(MapLoadError, match="not a nerf-nav map"):
        NerfMap.load(other)
    payload = torch.load(good, weights_only=True)
    payload["version"] = MAP_VERSION + 1
    future = tmp_path / "future.nerfmap"
    torch.save(payload, future)
    with pytest.raises(MapLoadError, match="version"):
        NerfMap.load(future)


def test_server_yaml_matches_config():
    from pathlib import Path

    import yaml

    from nerf_nav.config_utils import from_mapping
    from nerf_nav.nerf.map import NerfServerConfig

    path = Path(__file__).resolve().parents[3] / "ros_ws/src/nerf_nav/config/nerf_server.yaml"
    params = yaml.safe_load(path.read_text())["nerf_server"]["ros__parameters"]
    assert from_mapping(NerfServerConfig, params) == NerfServerConfig()  # defaults written once


def test_detail_patch_round_trip_and_hash(known_map, tmp_path):
    import dataclasses

    from nerf_nav.nerf.model import TerrainField

    # a patch's settings without a patch leave the hash alone (maps built before they existed keep theirs)
    idle = dataclasses.replace(known_map.model.config, detail_color_cell_m=0.1)
    same = TerrainField(AABB, idle)
    same.load_state_dict(known_map.model.state_dict())
    assert NerfMap(same, 200.0).map_hash == known_map.map_hash
    # a map with a patch saves and loads with its extra levels, and hashes differently
    field = TerrainField(AABB, dataclasses.replace(known_map.model.config, detail_fraction=0.5,
                                                   detail_color_cell_m=0.25, detail_height_cell_m=0.25))
    with torch.no_grad():
        field.height_grids[-1].fill_(0.3)
    patched = NerfMap(field, 200.0, metadata={"scenario": "known"}, device="cpu")
    patched.save(tmp_path / "p.nerfmap")
    loaded = NerfMap.load(tmp_path / "p.nerfmap", device="cpu")
    assert loaded.map_hash == patched.map_hash != known_map.map_hash
    assert loaded.model.bounds.shape == (3, 2, 2) and loaded.model.finest_height_cell_m == pytest.approx(0.25)
    xy = np.array([[0.0, 0.0]])
    np.testing.assert_allclose(loaded.features(xy), patched.features(xy), atol=1e-3)
