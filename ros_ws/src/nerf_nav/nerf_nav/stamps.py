"""Once per stamp: the memory of recently handled frames that stamp_sync and the arc
cycle share (plain Python, no rclpy).

A lockstep frame can reach a node twice: the determinism harness sends a frame again
when its answer is slow, and a replay can start over. `RecentStamps.seen` tells the
two apart. The newest handled stamp coming again is a repeat (its first result stands,
so state that advances per frame, e.g. a recovery counter, advances once). An older
handled stamp coming again means time went back (a bag played again from its start):
the memory is cleared and the frame is handled anew.
"""
from __future__ import annotations

from collections import OrderedDict
from typing import Any, Hashable

NEW, REPEAT = "new", "repeat"


class RecentStamps:
    """The results of the latest `keep` handled stamps, oldest first."""

    def __init__(self, keep: int) -> None:
        self.keep = max(1, int(keep))
        self._results: OrderedDict[Hashable, Any] = OrderedDict()

    def seen(self, stamp: Hashable) -> str:
        """REPEAT when `stamp` is the newest handled stamp; else NEW (an older handled
        stamp clears the memory first: time went back)."""
        if stamp in self._results:
            if stamp == next(reversed(self._results)):
                return REPEAT
            self._results.clear()
        return NEW

    def done(self, stamp: Hashable, result: Any = None) -> None:
        """`stamp` was handled with `result` (it becomes the newest)."""
        self._results[stamp] = result
        self._results.move_to_end(stamp)
        while len(self._results) > self.keep:
            self._results.popitem(last=False)

    def result(self, stamp: Hashable) -> Any:
        return self._results[stamp]

    def clear(self) -> None:
        self._results.clear()

    def __contains__(self, stamp: Hashable) -> bool:
        return stamp in self._results

    def __len__(self) -> int:
        return len(self._results)
