"""The camera mount: one transform for the stereo costmap and the simulator."""
import math

import numpy as np
import pytest

from nerf_nav.errors import ConfigError
from nerf_nav.planning.camera_mount import CameraMount, optical_to_base_transform
from nerf_nav.sim.camera import StereoRig


def test_optical_axes_map_to_base_link_pitched_down():
    p = 0.25
    t = optical_to_base_transform(0.4, 0.5, 1.5, p)
    assert np.allclose(t[:3, 2], [math.cos(p), 0.0, -math.sin(p)])  # optical z: forward, pitched down
    assert np.allclose(t[:3, 0], [0.0, -1.0, 0.0])  # optical x: right
    assert np.allclose(t[:3, 1], [-math.sin(p), 0.0, -math.cos(p)])  # optical y: down
    assert np.allclose(t[:3, :3] @ t[:3, :3].T, np.eye(3)) and np.allclose(t[:3, 3], [0.4, 0.5, 1.5])
    assert np.array_equal(t[3], [0.0, 0.0, 0.0, 1.0])


def test_the_mount_places_each_camera_half_the_baseline_off_centre():
    m = CameraMount(mount_x_m=0.3, mount_height_m=1.2, pitch_down_rad=0.1)
    left, right = m.optical_to_base(0.8, "left"), m.optical_to_base(0.8, "right")
    assert np.allclose(left[:3, 3], [0.3, 0.4, 1.2]) and np.allclose(right[:3, 3], [0.3, -0.4, 1.2])
    assert np.array_equal(left[:3, :3], right[:3, :3])
    with pytest.raises(ValueError):
        m.optical_to_base(0.8, "middle")
    with pytest.raises(ConfigError, match="pitch_down_rad"):
        CameraMount(pitch_down_rad=2.0)
    with pytest.raises(ConfigError, match="mount_height_m"):
        CameraMount(mount_height_m=0.0)


@pytest.mark.parametrize("kw", [{}, {"baseline_m": 0.8, "mount_x_m": 0.3, "pitch_down_rad": -0.2}])
def test_the_simulated_rig_renders_from_the_same_transform(kw):
    rig = StereoRig(**kw)
    for side in ("left", "right"):
        assert rig.base_to_camera(side).tobytes() == rig.mount.optical_to_base(rig.baseline_m, side).tobytes()
    defaults = CameraMount()
    assert StereoRig().mount == defaults  # one set of mount defaults
