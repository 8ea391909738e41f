"""Message <-> array conversions of the node shells (nerf_nav.nodes.conversions), edge cases included."""
from __future__ import annotations

import array
import math

import numpy as np
import pytest
from geometry_msgs.msg import PoseStamped
from nav_msgs.msg import OccupancyGrid, Odometry
from sensor_msgs.msg import CameraInfo, Image

from nerf_nav.errors import InputError
from nerf_nav.nodes.conversions import (
    array_to_image, camera_info_msg, checked_pose2d, float_image_to_array, goal_xy, grid_to_occupancy,
    image_to_array, occupancy_to_arrays, occupancy_to_grid, odometry_pose2d, quaternion_from_yaw, stamp_from_seconds,
    stamp_key, stereo_calibration,
)
from nerf_nav.planning.grid import Grid2D

STAMP = stamp_from_seconds(1.5)


def _image(encoding: str, width: int, height: int, step: int, n_bytes: int | None = None) -> Image:
    msg = Image(encoding=encoding, width=width, height=height, step=step)
    msg.data = bytes(range(256)) * (1 + (step * height if n_bytes is None else n_bytes) // 256)
    msg.data = msg.data[: step * height if n_bytes is None else n_bytes]
    return msg


# --- image_to_array --------------------------------------------------------
def test_image_to_array_rgb8_round_trip_and_bgr8_is_swapped():
    rgb = np.arange(4 * 5 * 3, dtype=np.uint8).reshape(4, 5, 3)
    msg = array_to_image(rgb, STAMP, "cam")
    assert (msg.encoding, msg.step) == ("rgb8", 15)
    assert np.array_equal(image_to_array(msg), rgb)
    msg.encoding = "bgr8"
    assert np.array_equal(image_to_array(msg), rgb[..., ::-1])


def test_image_to_array_mono8_and_padded_rows():
    mono = np.arange(3 * 4, dtype=np.uint8).reshape(3, 4)
    assert np.array_equal(image_to_array(array_to_image(mono, STAMP, "cam")), mono)
    padded = np.zeros((3, 6), np.uint8)  # step 6 > width 4: the padding is dropped
    padded[:, :4] = mono
    msg = Image(encoding="mono8", width=4, height=3, step=6, data=padded.tobytes())
    assert np.array_equal(image_to_array(msg), mono)


@pytest.mark.parametrize("encoding, width, height, step, n_bytes, match", [
    ("rgb16", 4, 3, 24, None, "encoding"),  # wrong encoding
    ("32FC1", 4, 3, 16, None, "encoding"),
    ("rgb8", 4, 3, 12, 20, "bytes"),  # short data
    ("rgb8", 4, 3, 12, 40, "bytes"),  # too much data
    ("rgb8", 4, 3, 8, None, "geometry"),  # step < 3 * width
    ("rgb8", 0, 3, 0, 0, "geometry"),  # empty
    ("rgb8", 100_000, 100_000, 300_000, 64, "bytes"),  # huge dimensions, little data
])
def test_image_to_array_rejects_malformed_images(encoding, width, height, step, n_bytes, match):
    with pytest.raises(InputError, match=match):
        image_to_array(_image(encoding, width, height, step, n_bytes))


# --- float_image_to_array --------------------------------------------------
def test_float_image_to_array_round_trip_and_padded_rows():
    depth = np.linspace(0, 1, 12, dtype=np.float32).reshape(3, 4)
    assert np.array_equal(float_image_to_array(array_to_image(depth, STAMP, "map")), depth)
    padded = np.zeros((3, 6), np.float32)
    padded[:, :4] = depth
    msg = Image(encoding="32FC1", width=4, height=3, step=24, data=padded.tobytes())
    assert np.array_equal(float_image_to_array(msg), depth)


@pytest.mark.parametrize("width, height, step, n_bytes, match", [
    (6, 3, 16, 48, "geometry"),  # width > step / 4: it used to return 4 columns silently
    (4, 3, 18, 54, "geometry"),  # step not a multiple of 4
    (4, 3, 16, 40, "bytes"),  # short data
    (0, 3, 0, 0, "geometry"),
])
def test_float_image_to_array_rejects_malformed_images(width, height, step, n_bytes, match):
    msg = Image(encoding="32FC1", width=width, height=height, step=step, data=bytes(n_bytes))
    with pytest.raises(InputError, match=match):
        float_image_to_array(msg)


def test_float_image_to_array_rejects_other_encodings():
    with pytest.raises(InputError, match="32FC1"):
        float_image_to_array(array_to_image(np.zeros((2, 2), np.uint8), STAMP, "map"))


# --- stereo_calibration ----------------------------------------------------
def _infos(fx: float = 200.0, baseline_m: float = 0.3, size=(320, 240)) -> tuple[CameraInfo, CameraInfo]:
    K = [[fx, 0, 160], [0, fx, 120], [0, 0, 1]]
    left = {"width": size[0], "height": size[1], "K": K, "P": [[fx, 0, 160, 0], [0, fx, 120, 0], [0, 0, 1, 0]]}
    right = dict(left, P=[[fx, 0, 160, -fx * baseline_m], [0, fx, 120, 0], [0, 0, 1, 0]])
    return camera_info_msg(left, STAMP, "l"), camera_info_msg(right, STAMP, "r")


def test_stereo_calibration_gives_k_and_baseline():
    K, baseline_m = stereo_calibration(*_infos(fx=250.0, baseline_m=0.25))
    assert K.shape == (3, 3) and K[0, 0] == 250.0 and K[0, 2] == 160.0
    assert baseline_m == pytest.approx(0.25)


@pytest.mark.parametrize("fx", [0.0, -10.0, math.nan, math.inf])
def test_stereo_calibration_rejects_bad_focal_length(fx):
    with pytest.raises(InputError, match="fx|non-finite"):
        stereo_calibration(*_infos(fx=fx))


@pytest.mark.parametrize("baseline_m", [0.0, -0.2])
def test_stereo_calibration_rejects_zero_or_negative_baseline(baseline_m):
    with pytest.raises(InputError, match="baseline"):
        stereo_calibration(*_infos(baseline_m=baseline_m))


def test_stereo_calibration_rejects_missing_p_and_size_mismatch():
    left, right = _infos()
    left.p = [0.0] * 12  # the default (uncalibrated) CameraInfo
    with pytest.raises(InputError, match="fx"):
        stereo_calibration(left, right)
    left, right = _infos()
    right.width = 640
    with pytest.raises(InputError, match="sizes differ"):
        stereo_calibration(left, right)
    left, right = _infos()
    nan_p = list(left.p)
    nan_p[6] = math.nan  # cy
    left.p = nan_p
    with pytest.raises(InputError, match="non-finite"):
        stereo_calibration(left, right)


# --- occupancy_to_arrays ---------------------------------------------------
def _occupancy(h: int = 3, w: int = 4, res: float = 0.5) -> OccupancyGrid:
    grid = Grid2D(np.zeros((h, w), np.float32), res, 10.0, -2.0, 0.3)
    occ = (np.arange(h * w) % 102 - 1).reshape(h, w).astype(np.int8)
    return grid_to_occupancy(grid, occ, STAMP)


def test_occupancy_round_trip_keeps_values_and_pose():
    msg = _occupancy()
    values, res, ox, oy, oyaw = occupancy_to_arrays(msg)
    assert values.shape == (3, 4) and values.dtype == np.int8
    assert np.array_equal(values.ravel(), np.arange(12) % 102 - 1)
    assert (res, ox, oy) == (0.5, 10.0, -2.0) and oyaw == pytest.approx(0.3)
    msg.data = list(msg.data)  # a plain list (as a Python publisher may set it) works too
    assert np.array_equal(occupancy_to_arrays(msg)[0], values)
    assert isinstance(_occupancy().data, array.array)


@pytest.mark.parametrize("mutate, match", [
    (lambda m: setattr(m, "data", m.data[:5]), "cells"),  # short data
    (lambda m: setattr(m.info, "resolution", 0.0), "resolution"),
    (lambda m: setattr(m.info, "resolution", math.nan), "resolution"),
    (lambda m: setattr(m.info, "resolution", math.inf), "resolution"),
    (lambda m: setattr(m.info, "width", 0), "empty"),
    (lambda m: setattr(m.info.origin.position, "x", math.nan), "origin.position.x"),
    (lambda m: setattr(m.info.origin.orientation, "w", math.inf), "origin.orientation.w"),
])
def test_occupancy_to_arrays_rejects_malformed_grids(mutate, match):
    msg = _occupancy()
    mutate(msg)
    with pytest.raises(InputError, match=match):
        occupancy_to_arrays(msg)



def test_occupancy_to_grid_is_the_cost_grid_with_the_pose():
    msg = _occupancy()
    grid = occupancy_to_grid(msg, 10.0)
    values = np.arange(12) % 102 - 1
    expected = np.where(values < 0, np.nan, values * 0.1).reshape(3, 4)
    assert grid.data.dtype == np.float32 and np.allclose(grid.data, expected, equal_nan=True)
    assert grid.data[0, 0] != grid.data[0, 0] and grid.data.ravel()[-1] == np.float32(1.0)
    assert (grid.resolution_m, grid.origin_x_m, grid.origin_y_m) == (0.5, 10.0, -2.0)
    assert grid.origin_yaw_rad == pytest.approx(0.3)
    msg.data[3] = 101  # not an occupancy value
    with pytest.raises(InputError):
        occupancy_to_grid(msg, 10.0)
    with pytest.raises(InputError, match="cells"):
        short = _occupancy()
        short.data = short.data[:5]
        occupancy_to_grid(short, 10.0)

# --- poses and goals -------------------------------------------------------
def test_odometry_pose2d_and_its_rejections():
    odom = Odometry()
    odom.pose.pose.position.x, odom.pose.pose.position.y = 3.0, -4.0
    odom.pose.pose.orientation = quaternion_from_yaw(0.5)
    x, y, yaw = odometry_pose2d(odom)
    assert (x, y) == (3.0, -4.0) and yaw == pytest.approx(0.5)
    for field, value in (("x", math.nan), ("y", math.inf), ("z", -math.inf)):
        bad = Odometry()
        bad.pose.pose.orientation.w = 1.0
        setattr(bad.pose.pose.position, field, value)
        with pytest.raises(InputError, match=f"position.{field}"):
            odometry_pose2d(bad)
    zero_q = Odometry()
    zero_q.pose.pose.orientation.w = 0.0
    with pytest.raises(InputError, match="zero quaternion"):
        odometry_pose2d(zero_q)
    nan_q = Odometry()
    nan_q.pose.pose.orientation.z = math.nan
    with pytest.raises(InputError, match="orientation.z"):
        checked_pose2d(nan_q.pose.pose)


def test_goal_xy_rejects_non_finite_goals_and_goals_outside_the_map():
    goal = PoseStamped()
    goal.pose.position.x, goal.pose.position.y = 50.0, 20.0
    assert goal_xy(goal) == (50.0, 20.0)
    assert goal_xy(goal, (0.0, 0.0, 120.0, 80.0)) == (50.0, 20.0)
    goal.pose.position.x = 500.0
    assert goal_xy(goal) == (500.0, 20.0)  # no region given: only finiteness is checked
    with pytest.raises(InputError, match="outside the map"):
        goal_xy(goal, (0.0, 0.0, 120.0, 80.0))
    goal.pose.position.x = math.nan
    with pytest.raises(InputError, match="position.x=nan"):
        goal_xy(goal)


# --- stamps ----------------------------------------------------------------
def test_stamp_from_seconds_rounds_once_and_adds_the_offset_exactly():
    assert stamp_key(stamp_from_seconds(2.9999999996)) == (3, 0)
    assert stamp_key(stamp_from_seconds(2.0, offset_ns=1)) == (2, 1)
    assert stamp_key(stamp_from_seconds(2.999999999, offset_ns=1)) == (3, 0)
    assert stamp_key(stamp_from_seconds(0.0)) == (0, 0)
