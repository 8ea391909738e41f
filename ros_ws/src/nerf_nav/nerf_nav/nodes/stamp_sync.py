"""Exact-stamp synchroniser for several input streams (no rclpy; tested directly).

The simulator stamps the left image, right image, both camera infos and the
odometry of one sensor frame with the same time, so frames are matched by exact
stamp (message_filters' ExactTime policy; message_filters is not on PyPI). The
queue is bounded: when more than `max_frames` stamps are pending, the oldest
incomplete frame (first seen earliest) is dropped and counted. A completed frame
does not drop the incomplete frames of older stamps: a message whose stamp is out
of order (another source, a replay, a bad stamp) must not cost the frame in
progress its answer; stale frames leave through the bound.

Each stamp completes once: a message of the newest completed stamp (a frame sent
again, e.g. by the bag re-run after a slow answer) is ignored and counted
(`duplicates`), so a frame is never processed twice. A message of an older completed
stamp means time went back (a bag played again from its start): the memory is cleared
and the frame is processed like a new one. Nodes downstream keep state
(the updater's samples, the planner's hysteresis, the arc selector's recovery), so a
second answer to one frame would make a run depend on timing.
"""
from __future__ import annotations

from collections import OrderedDict
from typing import Any, Hashable

from nerf_nav.stamps import REPEAT, RecentStamps


class ExactStampSync:
    """Collect one message per stream for a stamp; emit the set when complete."""

    def __init__(self, streams: tuple[str, ...], max_frames: int = 5, remember_completed: int = 100):
        if max_frames < 1:
            raise ValueError(f"max_frames={max_frames}: must be >= 1")
        self.streams = tuple(streams)
        self.max_frames = max_frames
        self.remember_completed = max(1, int(remember_completed))
        self._pending: OrderedDict[Hashable, dict[str, Any]] = OrderedDict()
        self._completed = RecentStamps(self.remember_completed)  # the latest completed stamps
        self.dropped = 0
        self.duplicates = 0

    def add(self, stream: str, stamp: Hashable, msg: Any) -> dict[str, Any] | None:
        """Add `msg` of `stream` at `stamp`; returns {stream: msg} once all streams have it."""
        if stream not in self.streams:
            raise KeyError(f"unknown stream {stream!r}")
        if self._completed.seen(stamp) == REPEAT:  # the newest frame, sent again (nerf_nav.stamps)
            self.duplicates += 1
            return None
        frame = self._pending.setdefault(stamp, {})
        frame[stream] = msg
        if len(frame) == len(self.streams):
            del self._pending[stamp]
            self._completed.done(stamp)
            return frame
        while len(self._pending) > self.max_frames:
            self._pending.popitem(last=False)
            self.dropped += 1
        return None

    @property
    def pending(self) -> int:
        return len(self._pending)

