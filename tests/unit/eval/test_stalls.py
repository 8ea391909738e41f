"""The longest spell a trajectory stays within a radius (eval/stalls.py)."""
from __future__ import annotations

import numpy as np

from nerf_nav.eval.stalls import longest_stall_s


def test_a_rover_that_drives_never_stalls_and_one_that_dithers_does_for_as_long_as_it_dithers():
    t = np.arange(0.0, 100.0, 2.0)
    driving = np.stack([t, 1.5 * t, np.zeros_like(t)], axis=1)  # 3 m per 2 s frame
    assert longest_stall_s(driving, 2.0) == 0.0
    dither = driving.copy()
    dither[10:40, 1] = dither[10, 1] + np.resize([0.0, 1.0, -1.0], 30)  # +-1 m from t = 20 s to 78 s
    assert longest_stall_s(dither, 2.0) == 78.0 - 20.0
    assert longest_stall_s(dither, 0.5) < 10.0  # a tighter radius: the same dither is movement
    assert longest_stall_s(np.zeros((1, 3)), 2.0) == 0.0
