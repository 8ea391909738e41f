"""Write a rosbag2 directory with MCAP storage (metadata version 9) from raw CDR.

The recorder node hands us serialized messages exactly as received (rclpy
`raw=True`), so nothing is deserialized on the hot path. Layout and metadata are
what `ros2 bag record -s mcap` writes, so `ros2 bag info/play` of a full Jazzy
install reads the bag; the offered QoS of each topic is stored so a replay (ours
or `ros2 bag play`) republishes latched topics as latched.
"""
from __future__ import annotations

import logging
from collections import Counter
from pathlib import Path

from rosbags.interfaces import Qos, QosDurability, QosHistory, QosLiveliness, QosReliability, QosTime
from rosbags.rosbag2 import StoragePlugin, Writer

from nerf_nav import qos_table
from nerf_nav.bag.typestore import typestore
from nerf_nav.contract import TopicSpec
from nerf_nav.errors import NerfNavError

LOG = logging.getLogger(__name__)

_ZERO = QosTime(0, 0)
_INFINITE = QosTime(0x7FFFFFFF, 0xFFFFFFFF)  # rmw's "infinite" duration as ros2 bag stores it


def _qos(reliability: QosReliability, durability: QosDurability, depth: int) -> Qos:
    return Qos(QosHistory.KEEP_LAST, depth, reliability, durability, _INFINITE, _INFINITE,
               QosLiveliness.AUTOMATIC, _INFINITE, False)


_RELIABILITY = {qos_table.RELIABLE: QosReliability.RELIABLE, qos_table.BEST_EFFORT: QosReliability.BEST_EFFORT}
_DURABILITY = {qos_table.VOLATILE: QosDurability.VOLATILE, qos_table.TRANSIENT_LOCAL: QosDurability.TRANSIENT_LOCAL}

#: The contract's profiles (`nerf_nav.qos_table.PROFILES`) as rosbag2 stores them.
QOS_PROFILES: dict[str, Qos] = {
    name: _qos(_RELIABILITY[spec.reliability], _DURABILITY[spec.durability], spec.depth)
    for name, spec in qos_table.PROFILES.items()
}


class BagError(NerfNavError):
    """A bag cannot be written or read (names the path)."""


class BagWriter:
    """Append raw messages of the contract's topics to a new MCAP rosbag2 directory."""

    def __init__(self, path: Path | str, topics: list[TopicSpec] | tuple[TopicSpec, ...]):
        self.path = Path(path)
        if self.path.exists():
            raise BagError(f"bag {self.path} already exists; choose a new directory")
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self._writer = Writer(self.path, version=9, storage_plugin=StoragePlugin.MCAP)
        self._writer.open()
        store = typestore()
        self._connections = {
            spec.name: self._writer.add_connection(
                spec.name, spec.msg_type, typestore=store, serialization_format="cdr",
                offered_qos_profiles=[QOS_PROFILES[spec.qos]],
            )
            for spec in topics
        }
        self.counts: Counter[str] = Counter()
        self._closed = False

    def write(self, topic: str, timestamp_ns: int, raw: bytes) -> None:
        """Append one serialized message received at `timestamp_ns`."""
        self._writer.write(self._connections[topic], int(timestamp_ns), bytes(raw))
        self.counts[topic] += 1

    @property
    def closed(self) -> bool:
        return self._closed

    def close(self) -> None:
        """Finish the MCAP file and write metadata.yaml (idempotent)."""
        if not self._closed:
            self._closed = True
            self._writer.close()
            LOG.info("bag %s closed: %d messages", self.path, sum(self.counts.values()))
