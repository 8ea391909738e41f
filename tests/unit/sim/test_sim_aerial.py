"""Aerial capture: ring poses as configured and a valid transforms.json."""
import json
import math

import numpy as np
import pytest

from nerf_nav.errors import InputError
from nerf_nav.sim.aerial import aerial_poses, capture_aerial


def test_aerial_poses_altitudes_and_pitch(tiny_world):
    alts = (10.0, 40.0, 120.0)
    poses = aerial_poses(tiny_world, n_images=30, altitudes_m=alts, pitch_deg=45.0)
    assert len(poses) == 30
    reg = tiny_world.region
    zs = tiny_world.ground_height_at(np.linspace(reg.x_min, reg.x_max, 64)[None, :],
                                     np.linspace(reg.y_min, reg.y_max, 32)[:, None])
    datum = float(np.mean(zs))
    assert sorted({p.altitude_m for p in poses}) == list(alts)
    cx, cy = reg.center
    for p in poses:
        z = p.c2w[:3, 2]  # optical axis (OpenCV)
        assert math.degrees(math.asin(-z[2])) == pytest.approx(45.0, abs=1e-9)
        assert p.c2w[2, 3] == pytest.approx(datum + p.altitude_m)
        assert abs(p.c2w[2, 0]) < 1e-12  # no roll: image x stays horizontal
        # looking inwards: the horizontal view direction points towards the region centre
        to_c = np.array([cx - p.c2w[0, 3], cy - p.c2w[1, 3]])
        assert to_c @ z[:2] > 0.99 * np.linalg.norm(to_c) * np.linalg.norm(z[:2])
    counts = [sum(p.altitude_m == a for p in poses) for a in alts]
    assert counts[0] > counts[-1]  # low rings need more images


def test_ring_poses_keep_their_values(tiny_world):
    """The rings are what every committed map was built from: a pose change is a new capture."""
    poses = aerial_poses(tiny_world, n_images=30, altitudes_m=(10.0, 40.0, 120.0), pitch_deg=45.0)
    reg = tiny_world.region
    cx, cy = reg.center
    hx, hy = 0.5 * reg.width_m, 0.5 * reg.height_m
    p = poses[0]  # lowest ring, first image: looks at (cx + 0.15 hx, cy) from further out, heading west
    back = p.altitude_m / math.tan(math.radians(45.0))
    assert p.c2w[0, 3] == pytest.approx(cx + 0.15 * hx + back, abs=1e-9)
    assert p.c2w[1, 3] == pytest.approx(cy, abs=1e-9)
    assert p.c2w[:3, 2] == pytest.approx([-math.sqrt(0.5), 0.0, -math.sqrt(0.5)], abs=1e-12)
    last = poses[-1]  # highest ring's look ellipse: 0.55 of the half extents
    from nerf_nav.sim.aerial import look_ellipse_radius

    eye, axis = last.c2w[:3, 3], last.c2w[:3, 2]
    datum = p.c2w[2, 3] - p.altitude_m
    hit = eye + axis * (datum - eye[2]) / axis[2]
    assert look_ellipse_radius(reg, hit[0], hit[1]) == pytest.approx(0.55, abs=1e-9)
    assert [sum(q.altitude_m == a for q in poses) for a in (10.0, 40.0, 120.0)] == [13, 10, 7]


def test_aerial_poses_reject_bad_arguments(tiny_world):
    with pytest.raises(InputError):
        aerial_poses(tiny_world, altitudes_m=())
    with pytest.raises(InputError):
        aerial_poses(tiny_world, pitch_deg=0.0)


def test_aerial_capture_writes_nerfstudio_transforms(tiny_world, tmp_path):
    cap = capture_aerial(tiny_world, tmp_path, n_images=8, width=64, height=48, altitudes_m=(15.0, 60.0),
                         held_out_every=4)
    meta = json.loads((tmp_path / "transforms.json").read_text())
    for key in ("fl_x", "fl_y", "cx", "cy", "w", "h", "camera_model", "frames", "aabb", "scenario", "seed"):
        assert key in meta
    assert meta["camera_model"] == "OPENCV" and (meta["w"], meta["h"]) == (64, 48)
    assert meta["cx"] == pytest.approx(32.0) and meta["scenario"] == "tiny"
    assert len(meta["frames"]) == 8 and cap.n_test == 2 and cap.n_train == 6
    assert [f["split"] for f in meta["frames"]].count("test") == 2
    (lo, hi) = np.asarray(meta["aabb"])
    assert np.all(hi > lo)
    for f in meta["frames"]:
        img = tmp_path / f["file_path"]
        depth = np.load(tmp_path / f["depth_file_path"])
        assert img.is_file() and depth.shape == (48, 64) and depth.dtype == np.float32
        m = np.asarray(f["transform_matrix"])
        assert m.shape == (4, 4)
        # OpenGL convention: the camera looks along -z, pitched 45 deg down
        view = -m[:3, 2]
        assert math.degrees(math.asin(-view[2])) == pytest.approx(45.0, abs=1e-6)
        # the centre pixel's depth reaches the terrain: camera height / sin(45) within the relief
        centre = depth[24, 32]
        assert np.isfinite(centre)
        assert centre == pytest.approx(f["altitude_m"] * math.sqrt(2), rel=0.25)


def test_look_ellipse_radius_is_the_ring_coordinate_the_poses_aim_at(tiny_world):
    from nerf_nav.sim.aerial import HIGH_RING_FRACTION, LOW_RING_FRACTION, look_ellipse_radius

    reg = tiny_world.region
    cx, cy = reg.center
    assert look_ellipse_radius(reg, cx, cy) == pytest.approx(0.0)
    assert look_ellipse_radius(reg, reg.x_max, cy) == pytest.approx(1.0)
    assert look_ellipse_radius(reg, cx, reg.y_min) == pytest.approx(1.0)
    # each pose's optical axis meets the ground datum on its ring's look ellipse
    alts = (10.0, 40.0, 120.0)
    poses = aerial_poses(tiny_world, n_images=30, altitudes_m=alts, pitch_deg=45.0)
    zs = tiny_world.ground_height_at(np.linspace(reg.x_min, reg.x_max, 64)[None, :],
                                     np.linspace(reg.y_min, reg.y_max, 32)[:, None])
    datum = float(np.mean(zs))
    for p in poses:
        eye, axis = p.c2w[:3, 3], p.c2w[:3, 2]
        hit = eye + axis * (datum - eye[2]) / axis[2]
        expect = {alts[0]: LOW_RING_FRACTION, alts[-1]: HIGH_RING_FRACTION}.get(p.altitude_m)
        if expect is not None:
            assert look_ellipse_radius(reg, hit[0], hit[1]) == pytest.approx(expect, abs=1e-6)


def test_grid_poses_look_at_points_over_the_whole_region_in_four_headings(tiny_world):
    reg = tiny_world.region
    alts = (25.0, 50.0)
    poses = aerial_poses(tiny_world, n_images=40, altitudes_m=alts, pitch_deg=45.0, pattern="grid")
    assert len(poses) == 40
    counts = [sum(p.altitude_m == a for p in poses) for a in alts]
    assert counts[0] == pytest.approx(2 * counts[1], abs=1)  # images per altitude ~ 1 / altitude
    zs = tiny_world.ground_height_at(np.linspace(reg.x_min, reg.x_max, 64)[None, :],
                                     np.linspace(reg.y_min, reg.y_max, 32)[:, None])
    datum = float(np.mean(zs))
    hits, headings = [], []
    for p in poses:
        eye, axis = p.c2w[:3, 3], p.c2w[:3, 2]
        assert math.degrees(math.asin(-axis[2])) == pytest.approx(45.0, abs=1e-9)
        assert eye[2] == pytest.approx(datum + p.altitude_m)
        hits.append(eye[:2] + axis[:2] * (datum - eye[2]) / axis[2])
        headings.append(math.atan2(axis[1], axis[0]))
    hits = np.array(hits)
    inner_x = (reg.x_min + 0.05 * reg.width_m - 1e-6, reg.x_max - 0.05 * reg.width_m + 1e-6)
    inner_y = (reg.y_min + 0.05 * reg.height_m - 1e-6, reg.y_max - 0.05 * reg.height_m + 1e-6)
    assert np.all((hits[:, 0] >= inner_x[0]) & (hits[:, 0] <= inner_x[1]))
    assert np.all((hits[:, 1] >= inner_y[0]) & (hits[:, 1] <= inner_y[1]))
    # the lowest altitude's look points spread over the region: every quarter of it holds some
    low = hits[:counts[0]]
    cx, cy = reg.center
    quarters = {(x > cx, y > cy) for x, y in low}
    assert len(quarters) == 4
    # each image turns 90 deg left of the last, every 8th by 180 deg: the held-out views
    # (every 8th frame) face every way, not one
    turns = np.mod(np.diff(headings), 2 * math.pi)
    g = np.arange(1, len(poses))
    assert np.allclose(turns, np.where(g % 8 == 0, math.pi, math.pi / 2), atol=1e-9)
    held_out = {round(math.degrees(headings[i])) % 360 for i in range(7, len(poses), 8)}
    assert len(held_out) >= 3
    with pytest.raises(InputError, match="pattern"):
        aerial_poses(tiny_world, pattern="spiral")
