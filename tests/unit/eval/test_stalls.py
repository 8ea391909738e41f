"""The longest spell a trajectory stays within a radius (eval/stalls.py)."""
from __future__ import annotations

import numpy as np

from nerf_nav.eval.stalls import checks_fired, longest_stall_s


def test_a_rover_that_drives_never_stalls_and_one_that_dithers_does_for_as_long_as_it_dithers():
    t = np.arange(0.0, 100.0, 2.0)
    driving = np.stack([t, 1.5 * t, np.zeros_like(t)], axis=1)  # 3 m per 2 s frame
    assert longest_stall_s(driving, 2.0) == 0.0
    dither = driving.copy()
    dither[10:40, 1] = dither[10, 1] + np.resize([0.0, 1.0, -1.0], 30)  # +-1 m from t = 20 s to 78 s
    assert longest_stall_s(dither, 2.0) == 78.0 - 20.0
    assert longest_stall_s(dither, 0.5) < 10.0  # a tighter radius: the same dither is movement
    assert longest_stall_s(np.zeros((1, 3)), 2.0) == 0.0


def test_the_no_progress_check_fires_once_per_timeout_of_dithering():
    t = np.arange(0.0, 100.0, 2.0)
    dither = np.stack([t, 1.5 * np.minimum(t, 20.0) + t % 4 / 2, np.zeros_like(t)], axis=1)  # put from 20 s on
    assert checks_fired(dither, 2.0, 20.0) == (98 - 20) // 20  # at 40, 60, 80 s
    assert checks_fired(dither, 2.0, 200.0) == 0 and checks_fired(np.zeros((1, 3)), 2.0, 20.0) == 0
