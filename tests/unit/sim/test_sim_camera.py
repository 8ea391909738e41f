"""Pinhole intrinsics, stereo rig mount and CameraInfo contents."""
import math

import numpy as np
import pytest

from nerf_nav.errors import ConfigError
from nerf_nav.sim.camera import PinholeCamera, StereoRig, camera_info, look_at, opencv_to_opengl_c2w


def test_pinhole_intrinsics():
    cam = PinholeCamera(320, 240, 90.0)
    # hfov 90 deg: fx = (w/2) / tan(45 deg) = 160
    np.testing.assert_allclose(cam.K, [[160, 0, 159.5], [0, 160, 119.5], [0, 0, 1]])
    uv = cam.project(np.array([[1.0, -0.5, 2.0]]))
    np.testing.assert_allclose(uv, [[159.5 + 80, 119.5 - 40]])


def test_camera_info_baseline_in_p():
    rig = StereoRig(baseline_m=0.8)
    left, right = camera_info(rig, "left"), camera_info(rig, "right")
    fx = left["K"][0, 0]
    assert left["P"][0, 3] == 0.0
    assert right["P"][0, 3] == pytest.approx(-fx * 0.8)
    # the baseline a stereo node recovers from P equals the rig's
    assert -right["P"][0, 3] / right["P"][0, 0] == pytest.approx(rig.baseline_m)
    assert left["frame_id"] != right["frame_id"]
    assert (left["width"], left["height"]) == (rig.width, rig.height)
    with pytest.raises(ValueError):
        camera_info(rig, "middle")


def test_stereo_mount_is_rectified_and_pitched():
    rig = StereoRig(baseline_m=1.0, mount_height_m=1.5, pitch_down_rad=0.25)
    tl, tr = rig.base_to_camera("left"), rig.base_to_camera("right")
    for t in (tl, tr):
        np.testing.assert_allclose(t[:3, :3].T @ t[:3, :3], np.eye(3), atol=1e-12)
        assert np.linalg.det(t[:3, :3]) == pytest.approx(1.0)
    np.testing.assert_allclose(tl[:3, :3], tr[:3, :3])  # parallel axes
    # the right camera sits +baseline along the left camera's x axis (image right)
    np.testing.assert_allclose(tl[:3, :3].T @ (tr[:3, 3] - tl[:3, 3]), [1.0, 0, 0], atol=1e-12)
    assert tl[1, 3] == pytest.approx(0.5) and tl[2, 3] == pytest.approx(1.5)  # left = +y in base_link
    z = tl[:3, 2]  # optical axis: forward and down by the pitch
    assert math.atan2(-z[2], z[0]) == pytest.approx(0.25)
    with pytest.raises(ConfigError, match="baseline_m"):
        StereoRig(baseline_m=0.0)


def test_look_at_and_opengl_conversion():
    c2w = look_at(np.array([0.0, 0.0, 10.0]), np.array([10.0, 0.0, 0.0]))
    np.testing.assert_allclose(c2w[:3, 2], np.array([1, 0, -1]) / math.sqrt(2))
    gl = opencv_to_opengl_c2w(c2w)
    np.testing.assert_allclose(-gl[:3, 2], c2w[:3, 2])  # OpenGL looks along -z
    np.testing.assert_allclose(gl[:3, 1], -c2w[:3, 1])  # and y is up
