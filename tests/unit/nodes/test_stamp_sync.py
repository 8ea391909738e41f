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
    assert sync.pending == 2 and sync.dropped == 3  # the bound dropped the oldest again
    assert sync.add("right", (9, 0), "R9") == {"left": "L9", "right": "R9"}
    assert sync.pending == 1 and sync.dropped == 3
    for k in (10, 11):
        sync.add("left", (k, 0), k)
    assert sync.pending == 2 and sync.dropped == 4  # stale frames leave through the bound


def test_stamp_sync_out_of_order_frame_does_not_drop_the_frame_in_progress():
    sync = ExactStampSync(("left", "right", "odom"), max_frames=5)
    sync.add("odom", (2, 1), "O2")  # a sensor frame in progress ...
    sync.add("left", (2, 1), "L2")
    for stream in ("left", "right"):  # ... while a frame stamped far ahead completes
        sync.add(stream, (100001, 0), stream)
    assert sync.add("odom", (100001, 0), "probe") is not None
    assert sync.add("right", (2, 1), "R2") == {"odom": "O2", "left": "L2", "right": "R2"}
    assert sync.dropped == 0


def test_stamp_sync_completes_each_stamp_once():
    """A frame sent again after it completed (a re-run's resend) is not processed twice."""
    sync = ExactStampSync(("left", "right"), max_frames=3, remember_completed=2)
    sync.add("left", (1, 0), "L1")
    assert sync.add("right", (1, 0), "R1") is not None
    assert sync.add("left", (1, 0), "L1 again") is None
    assert sync.add("right", (1, 0), "R1 again") is None
    assert sync.duplicates == 2 and sync.pending == 0
    for k in (2, 3):
        sync.add("left", (k, 0), k)
        assert sync.add("right", (k, 0), k) is not None
    sync.add("left", (2, 0), "L2: time went back")  # an older completed frame: a replay restarted
    assert sync.add("right", (2, 0), "R2") == {"left": "L2: time went back", "right": "R2"}
    assert sync.add("left", (3, 0), "L3 again") is None  # the memory starts anew from frame 2 ...
    assert sync.add("right", (3, 0), "R3 again") is not None  # ... so frame 3 is new again
    assert sync.duplicates == 2


def test_stamp_from_seconds_carries_rounding_into_seconds():
    from nerf_nav.nodes.conversions import seconds_from_stamp, stamp_from_seconds

    # 0.05 s physics steps accumulate to 2.9999999999999996, which must be t = 3 s.
    t = sum([0.05] * 60)
    stamp = stamp_from_seconds(t)
    assert (stamp.sec, stamp.nanosec) == (3, 0)
    assert abs(seconds_from_stamp(stamp_from_seconds(12.345678901)) - 12.345678901) < 1e-9


def test_recent_stamps_tells_a_repeat_from_time_going_back():
    from nerf_nav.stamps import NEW, REPEAT, RecentStamps

    memory = RecentStamps(keep=3)
    assert memory.seen((1, 0)) == NEW
    memory.done((1, 0), "a")
    memory.done((2, 0), "b")
    assert memory.seen((2, 0)) == REPEAT and memory.result((2, 0)) == "b"
    assert memory.seen((1, 0)) == NEW and len(memory) == 0  # older: time went back, forgotten
    for k in range(5):
        memory.done((k, 0))
    assert len(memory) == 3 and (1, 0) not in memory and (4, 0) in memory
