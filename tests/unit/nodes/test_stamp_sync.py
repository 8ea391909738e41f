from nerf_nav.nodes.stamp_sync import ExactStampSync


def test_stamp_sync_emits_complete_frames_only():
    sync = ExactStampSync(("left", "right", "odom"), max_frames=3)
    assert sync.add("left", (1, 0), "L1") is None
    assert sync.add("right", (1, 0), "R1") is None
    assert sync.add("odom", (1, 0), "O1") == {"left": "L1", "right": "R1", "odom": "O1"}
    assert sync.pending == 0


def test_stamp_sync_bounded_queue_drops_oldest_and_stale():
    sync = ExactStampSync(("left", "right"), max_frames=2)
    for k in range(4):
        sync.add("left", (k, 0), k)  # rights never come for these
    assert sync.pending == 2 and sync.dropped == 2
    sync.add("left", (9, 0), "L9")
    assert sync.add("right", (9, 0), "R9") == {"left": "L9", "right": "R9"}
    assert sync.pending == 0  # the older incomplete frames were dropped with it
    assert sync.dropped == 4


def test_stamp_from_seconds_carries_rounding_into_seconds():
    from nerf_nav.nodes.conversions import seconds_from_stamp, stamp_from_seconds

    # 0.05 s physics steps accumulate to 2.9999999999999996, which must be t = 3 s.
    t = sum([0.05] * 60)
    stamp = stamp_from_seconds(t)
    assert (stamp.sec, stamp.nanosec) == (3, 0)
    assert abs(seconds_from_stamp(stamp_from_seconds(12.345678901)) - 12.345678901) < 1e-9
