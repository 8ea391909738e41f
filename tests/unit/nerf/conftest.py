"""Fixtures of the NeRF-core tests: small synthetic captures and hand-built maps."""
from __future__ import annotations

import pytest
from nerf_known_map import make_known_map

from nerf_nav.nerf.map import FeatureConfig, NerfMap
from support.nerf_synthetic import SyntheticConfig, write_synthetic_capture


@pytest.fixture(scope="session")
def flat_capture_dir(tmp_path_factory):
    """A flat textured plane at z = 0 (30 m x 20 m), 16 views of 64 x 48 px."""
    out = tmp_path_factory.mktemp("flat_capture")
    cfg = SyntheticConfig(size_x_m=30.0, size_y_m=20.0, flat=True, n_images=16, width=64, height=48,
                          altitudes_m=(10.0, 15.0), test_every=4, seed=1)
    write_synthetic_capture(out, cfg)
    return out


@pytest.fixture(scope="session")
def terrain_capture_dir(tmp_path_factory):
    """A small crater/rock terrain (40 m x 30 m), 12 views of 48 x 36 px."""
    out = tmp_path_factory.mktemp("terrain_capture")
    cfg = SyntheticConfig(size_x_m=40.0, size_y_m=30.0, n_images=12, width=48, height=36, n_rocks=40,
                          altitudes_m=(12.0, 18.0), test_every=4, seed=2)
    write_synthetic_capture(out, cfg)
    return out


@pytest.fixture
def known_map() -> NerfMap:
    return make_known_map(FeatureConfig(n_rays=9, patch_size_m=1.0, camera_z_m=20.0))
