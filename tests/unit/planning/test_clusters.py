"""Unsupervised terrain clusters isolate the synthetic rock field."""
import numpy as np
import pytest

from nerf_nav.errors import ConfigError, InputError
from nerf_nav.planning.clusters import ClusterConfig, best_cluster_iou, segment_terrain
from support.planning_synthetic import TEXTURE_LED_CLUSTERS, rock_field_scene


@pytest.fixture(scope="module")
def scene():
    return rock_field_scene(np.random.default_rng(0), shape=(80, 160), resolution_m=2.0, sub=6)


def test_clusters_isolate_rock_field_without_sub_cell_texture(scene):
    cfg = ClusterConfig(w_albedo=1.0, w_rough=1.0, feature_sigma_m=5.0)  # the settings that suit a render-only input
    lab = segment_terrain(scene.rgb, scene.height_m, scene.resolution_m, cfg)
    assert lab.shape == scene.rock_mask.shape and lab.dtype == np.int32
    assert lab.min() == 0
    assert best_cluster_iou(lab, scene.rock_mask) >= 0.7


def test_clusters_are_deterministic_with_seed(scene):
    a = segment_terrain(scene.rgb, scene.height_m, scene.resolution_m, ClusterConfig(seed=3))
    b = segment_terrain(scene.rgb, scene.height_m, scene.resolution_m, ClusterConfig(seed=3))
    assert np.array_equal(a, b)


def test_clusters_small_components_merged(scene):
    cfg = ClusterConfig(min_cluster_area_m2=400.0)
    lab = segment_terrain(scene.rgb, scene.height_m, scene.resolution_m, cfg)
    sizes = np.bincount(lab.ravel()) * scene.resolution_m ** 2
    assert sizes.min() >= 400.0


def test_best_cluster_iou_hand_computed():
    lab = np.array([[0, 0, 1], [0, 1, 1]])
    mask = np.array([[False, False, True], [False, False, True]])
    # cluster 1: intersection 2, union 3 -> 2/3
    assert best_cluster_iou(lab, mask) == pytest.approx(2 / 3)


def test_clusters_bad_input():
    with pytest.raises(InputError):
        segment_terrain(np.zeros((4, 4, 3)), np.zeros((4, 5)), 1.0)
    with pytest.raises(ConfigError, match="method"):
        ClusterConfig(method="sam")


def test_clusters_with_sub_cell_texture_isolate_rock_field(scene):
    lab = segment_terrain(scene.rgb, scene.height_m, scene.resolution_m, TEXTURE_LED_CLUSTERS, cell_texture=scene.cell_texture)
    assert best_cluster_iou(lab, scene.rock_mask) >= 0.7


def test_cell_texture_from_fine_is_block_std():
    from nerf_nav.planning.clusters import cell_texture_from_fine

    g = np.zeros((4, 6))
    g[0:2, 0:2] = [[0.0, 1.0], [0.0, 1.0]]  # block (0, 0): values 0, 1, 0, 1 -> std 0.5
    t = cell_texture_from_fine(g, 2)
    assert t.shape == (2, 3) and t[0, 0] == pytest.approx(0.5) and t[1, 2] == 0.0
    with pytest.raises(InputError):
        cell_texture_from_fine(np.zeros((5, 6)), 2)
