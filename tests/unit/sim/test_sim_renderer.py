"""Renderer geometry: depth of known planes and rocks, shadows, stereo poses, clear GL errors."""
import math

import numpy as np
import pytest

from nerf_nav.sim.camera import PinholeCamera, StereoRig, look_at
from nerf_nav.sim.renderer import RenderConfig, RendererUnavailableError, TerrainRenderer
from nerf_nav.sim.rover import pose_matrix
from nerf_nav.sim.world import World

from sim_helpers import make_rocks

CAM = PinholeCamera(160, 120, 70.0)


def _assert_depth_close(actual, expected, rtol=2e-3):
    """Rendered vs analytic depth: all pixels within 3 %, all but 0.1 % within ``rtol``.

    The exceptions are single pixels on level-of-detail borders where a ray passes a
    T-junction crack and hits the skirt a few cm below the surface.
    """
    assert np.all(np.isfinite(actual)), "holes in the terrain"
    rel = np.abs(actual - expected) / np.maximum(expected, 1.0)
    assert rel.max() < 0.03
    assert np.mean(rel > rtol) < 1e-3


def _analytic_plane_depth(c2w, cam, a, b, c):
    """z-depth of plane z = a x + b y + c for every pixel (inf where the ray misses it)."""
    d = cam.rays() @ c2w[:3, :3].T  # world directions with z_cam = 1
    e = c2w[:3, 3]
    denom = d[..., 2] - a * d[..., 0] - b * d[..., 1]
    with np.errstate(divide="ignore", invalid="ignore"):
        t = (a * e[0] + b * e[1] + c - e[2]) / denom
    return np.where(t > 0, t, np.inf)


@pytest.fixture(scope="module")
def plane_renderer(flat_region):
    a, b, c = 0.05, -0.02, 1.0
    w = World.from_height_function(flat_region, lambda x, y: a * x + b * y + c)
    r = TerrainRenderer(w, RenderConfig(texture_detail=0.0))
    yield r, (a, b, c)
    r.release()


@pytest.mark.parametrize("eye, target", [((0.0, 0.0, 3.0), (10.0, 2.0, 0.0)), ((5.0, -5.0, 20.0), (0.0, 0.0, 0.0)),
                                         ((-3.0, 4.0, 2.5), (-3.0, 40.0, 1.0))])
def test_renderer_depth_of_plane_matches_analytic(plane_renderer, eye, target):
    r, (a, b, c) = plane_renderer
    c2w = look_at(np.array(eye), np.array(target))
    out = r.render(c2w, CAM)
    ref = _analytic_plane_depth(c2w, CAM, a, b, c)
    ok = np.isfinite(ref) & (ref < 150.0)  # near field: the plane is inside the fine levels
    assert ok.mean() > 0.3
    _assert_depth_close(out.depth[ok], ref[ok])
    # sky (+inf) where the ray climbs faster than any terrain of this finite world (grid heights < 35 m)
    d = CAM.rays() @ c2w[:3, :3].T
    sky = d[..., 2] > 0.2 * np.hypot(d[..., 0], d[..., 1])
    assert np.all(np.isinf(out.depth[sky]))
    assert out.rgb.shape == (CAM.height, CAM.width, 3) and out.rgb.dtype == np.uint8


def test_renderer_depth_of_rock_top(flat_region):
    rocks = make_rocks([0.0], [0.0], [0.3], radius=0.4)
    w = World.from_height_function(flat_region, lambda x, y: 0 * x, rocks=rocks)
    r = TerrainRenderer(w, rock_shape_noise=0.0)
    try:
        c2w = look_at(np.array([0.0, 0.0, 5.0]), np.array([0.0, 0.0, 0.0]))
        out = r.render(c2w, PinholeCamera(161, 121, 40.0))
        # icosphere vertex at the pole: the rock top is exactly 0.3 m above ground, 4.7 m below the camera
        assert out.depth[60, 80] == pytest.approx(4.7, abs=0.01)
        # z-depth (not range) of the flat ground is 5 m in every corner pixel of a nadir view
        assert out.depth[5, 5] == pytest.approx(5.0, abs=1e-3)
        assert out.depth[115, 155] == pytest.approx(5.0, abs=1e-3)
    finally:
        r.release()


def test_renderer_rock_casts_shadow(flat_region):
    sun = np.array([0.0, -math.cos(math.radians(20)), math.sin(math.radians(20))])  # low sun in the south
    rocks = make_rocks([0.0], [0.0], [0.4], radius=0.3)
    lit = World.from_height_function(flat_region, lambda x, y: 0 * x, sun_dir=tuple(sun))
    shaded = World.from_height_function(flat_region, lambda x, y: 0 * x, rocks=rocks, sun_dir=tuple(sun))
    c2w = look_at(np.array([0.0, 0.5, 6.0]), np.array([0.0, 0.5, 0.0]))
    cam = PinholeCamera(121, 121, 40.0)
    images = []
    for w in (lit, shaded):
        r = TerrainRenderer(w, texture_detail=0.0)
        images.append(r.render(c2w, cam).rgb.astype(float).mean(axis=2))
        r.release()
    # ground 0.6-0.9 m north of the rock (shadow length 0.4/tan(20 deg) = 1.1 m) is darker with the rock
    def px(x, y):  # pixel of a ground point for this nadir camera
        p = np.linalg.inv(c2w) @ np.array([x, y, 0.0, 1.0])
        u, v = cam.project(p[None, :3])[0]
        return int(round(v)), int(round(u))
    shadow_px = px(0.0, 0.75)
    far_px = px(1.5, -1.0)
    assert images[1][shadow_px] < 0.5 * images[0][shadow_px]
    assert images[1][far_px] == pytest.approx(images[0][far_px], abs=2)


def test_renderer_stereo_pair_geometry(plane_renderer):
    r, (a, b, c) = plane_renderer
    rig = StereoRig(width=160, height=120, baseline_m=1.0)
    base = pose_matrix(0.0, 0.0, c, 0.3, 0.0, 0.0)
    st = r.render_stereo(base, rig)
    np.testing.assert_allclose(st.left_c2w, base @ rig.base_to_camera("left"))
    offset = st.left_c2w[:3, :3].T @ (st.right_c2w[:3, 3] - st.left_c2w[:3, 3])
    np.testing.assert_allclose(offset, [1.0, 0.0, 0.0], atol=1e-9)
    ref = _analytic_plane_depth(st.left_c2w, rig.camera, a, b, c)
    ok = np.isfinite(ref) & (ref < 60)
    _assert_depth_close(st.left_depth[ok], ref[ok])
    assert not np.array_equal(st.left_rgb, st.right_rgb)


def test_renderer_without_gl_raises_clear_error(monkeypatch, flat_region):
    import moderngl

    def broken(*args, **kwargs):
        raise RuntimeError("no EGL display")

    monkeypatch.setattr(moderngl, "create_standalone_context", broken)
    w = World.from_height_function(flat_region, lambda x, y: 0 * x)
    with pytest.raises(RendererUnavailableError, match="EGL"):
        TerrainRenderer(w)


def test_render_config_defaults_overrides_and_validation():
    import dataclasses

    from nerf_nav.errors import ConfigError

    for f in dataclasses.fields(RenderConfig):
        assert f.metadata.get("doc"), f"RenderConfig.{f.name} has no doc line"
    base = RenderConfig(shadow_map_size=2048)
    assert dataclasses.replace(base, shadows=False) == RenderConfig(shadow_map_size=2048, shadows=False)
    with pytest.raises(ConfigError, match="near_m"):
        RenderConfig(near_m=10.0, far_m=5.0)
    with pytest.raises(TypeError):
        TerrainRenderer(None, no_such_setting=1)  # unknown overrides fail before any GL work
