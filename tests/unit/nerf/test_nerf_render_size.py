"""One raster size rule: the cell count nerf_server checks against max_pixels is the one rendered."""
from __future__ import annotations

import os

import pytest

from nerf_nav.errors import InputError
from nerf_nav.nerf.map import raster_shape

# extents of 10.4 and 10.6 cells (round 10 / 11, ceil 11), an exact 20 and a near-integer one
REGIONS = [(-5.0, -2.0, 0.2, 3.2, 0.5), (-5.0, -2.0, 0.3, 3.3, 0.5), (-10.0, -5.0, 10.0, 5.0, 0.5),
           (-3.0, -3.0, 3.0 + 1e-9, 2.0, 0.25), (-4.0, -1.0, 4.0, 1.0, 0.3)]


@pytest.mark.parametrize("region", REGIONS)
def test_raster_shape_is_the_rendered_shape(known_map, region):
    rgb, depth = known_map.render_top_down(*region)
    assert raster_shape(*region) == depth.shape == rgb.shape[:2]
    assert raster_shape(*region) == known_map.feature_raster(*region).shape[:2]


@pytest.mark.parametrize("region", [(0.0, 0.0, 0.0, 1.0, 0.5), (0.0, 0.0, 1.0, 1.0, 0.0),
                                    (0.0, 0.0, float("nan"), 1.0, 0.5), (-1e300, 0.0, 1e300, 1.0, 1e-300)])
def test_raster_shape_refuses_bad_regions(region):
    with pytest.raises(InputError):
        raster_shape(*region)


def test_server_checks_max_pixels_on_the_rendered_count(known_map, tmp_path):
    pytest.importorskip("rclpy")
    import rclpy
    from nerf_nav_msgs.srv import RenderTopDown
    from rclpy.parameter import Parameter

    from nerf_nav.nodes.nerf_server_node import NerfServerNode
    from support.ros_graph import next_domain_id

    path = tmp_path / "known.nerfmap"
    known_map.save(path)
    region = dict(x_min_m=-5.0, y_min_m=-2.0, x_max_m=0.2, y_max_m=3.2, resolution_m=0.5)  # 10.4 x 10.4 cells
    h, w = raster_shape(-5.0, -2.0, 0.2, 3.2, 0.5)
    assert (h, w) == (11, 11)  # round() would have checked 10 x 10 = 100 pixels
    os.environ.pop("ROS_LOCALHOST_ONLY", None)
    os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
    ctx = rclpy.Context()
    rclpy.init(context=ctx, domain_id=next_domain_id())
    try:
        for max_pixels, ok in ((h * w, True), (h * w - 1, False)):
            node = NerfServerNode(context=ctx, parameter_overrides=[Parameter("map_path", value=str(path)),
                                                                    Parameter("max_pixels", value=max_pixels)])
            try:
                srv = {s.srv_name: s.callback for s in node.services}["/nerf/render_top_down"]
                response = srv(RenderTopDown.Request(**region), RenderTopDown.Response())
                assert response.success is ok, response.message
                if ok:
                    assert (response.info.height, response.info.width) == (h, w)
                    assert (response.rgb.height, response.rgb.width) == (h, w)
                else:
                    assert f"{w}x{h} pixels" in response.message
            finally:
                node.destroy_node()
    finally:
        rclpy.try_shutdown(context=ctx)
