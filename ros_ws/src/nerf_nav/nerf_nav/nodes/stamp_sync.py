"""Exact-stamp synchroniser for several input streams (no rclpy; tested directly).

The simulator stamps the left image, right image, both camera infos and the
odometry of one sensor frame with the same time, so frames are matched by exact
stamp (message_filters' ExactTime policy; message_filters is not on PyPI). The
queue is bounded: when more than `max_frames` stamps are pending, the oldest
incomplete frame is dropped and counted.
"""
from __future__ import annotations

from collections import OrderedDict
from typing import Any, Hashable


class ExactStampSync:
    """Collect one message per stream for a stamp; emit the set when complete."""

    def __init__(self, streams: tuple[str, ...], max_frames: int = 5):
        if max_frames < 1:
            raise ValueError(f"max_frames={max_frames}: must be >= 1")
        self.streams = tuple(streams)
        self.max_frames = max_frames
        self._pending: OrderedDict[Hashable, dict[str, Any]] = OrderedDict()
        self.dropped = 0

    def add(self, stream: str, stamp: Hashable, msg: Any) -> dict[str, Any] | None:
        """Add `msg` of `stream` at `stamp`; returns {stream: msg} once all streams have it."""
        if stream not in self.streams:
            raise KeyError(f"unknown stream {stream!r}")
        frame = self._pending.setdefault(stamp, {})
        frame[stream] = msg
        if len(frame) == len(self.streams):
            del self._pending[stamp]
            # Older incomplete frames can never complete in order: drop them.
            for old in [s for s in self._pending if s < stamp] if _orderable(stamp) else []:
                del self._pending[old]
                self.dropped += 1
            return frame
        while len(self._pending) > self.max_frames:
            self._pending.popitem(last=False)
            self.dropped += 1
        return None

    @property
    def pending(self) -> int:
        return len(self._pending)


def _orderable(stamp: Hashable) -> bool:
    return isinstance(stamp, (int, float, tuple))
