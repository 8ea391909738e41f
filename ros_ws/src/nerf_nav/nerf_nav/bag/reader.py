"""Read rosbag2 directories (any storage rosbags supports) with clear errors."""
from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Iterator

from rosbags.rosbag2 import Reader

from nerf_nav.bag.typestore import bag_typestore
from nerf_nav.bag.writer import BagError


@dataclass
class TopicSummary:
    name: str
    msg_type: str
    count: int
    serialization_format: str
    offered_qos: list = field(default_factory=list)


@dataclass
class BagSummary:
    """What `ros2 bag info` prints."""

    path: Path
    storage: str
    duration_s: float
    start_ns: int
    end_ns: int
    message_count: int
    size_bytes: int
    topics: list[TopicSummary]


def open_reader(path: Path | str) -> Reader:
    """Open a bag directory; BagError naming the file if it is missing or corrupt."""
    path = Path(path)
    if not path.exists():
        raise BagError(f"bag {path} does not exist")
    try:
        reader = Reader(path)
        reader.open()
    except Exception as exc:  # rosbags raises several types for bad files
        raise BagError(f"cannot read bag {path}: {type(exc).__name__}: {exc}") from None
    return reader


def summarize(path: Path | str) -> BagSummary:
    """Topics, types, counts and duration of a bag (from its metadata)."""
    reader = open_reader(path)
    try:
        topics = [
            TopicSummary(c.topic, c.msgtype, c.msgcount, getattr(c.ext, "serialization_format", "cdr"),
                         list(getattr(c.ext, "offered_qos_profiles", [])))
            for c in reader.connections
        ]
        size = sum(p.stat().st_size for p in Path(path).iterdir() if p.is_file())
        import yaml

        meta = yaml.safe_load((Path(path) / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
        storage = meta.get("storage_identifier", "?")
        return BagSummary(Path(path), storage, reader.duration / 1e9, reader.start_time,
                          reader.end_time, reader.message_count, size, topics)
    finally:
        reader.close()


def iter_raw(path: Path | str, topics: list[str] | None = None) -> Iterator[tuple[str, str, int, bytes]]:
    """Yield (topic, msg_type, timestamp_ns, raw_cdr) in time order; BagError if truncated."""
    reader = open_reader(path)
    try:
        connections = [c for c in reader.connections if topics is None or c.topic in topics]
        try:
            for conn, timestamp, raw in reader.messages(connections=connections):
                yield conn.topic, conn.msgtype, timestamp, raw
        except Exception as exc:
            raise BagError(f"bag {path} is truncated or corrupt: {type(exc).__name__}: {exc}") from None
    finally:
        reader.close()


def iter_messages(path: Path | str, topics: list[str] | None = None):
    """Yield (topic, timestamp_ns, message) deserialized with our typestore (our message types
    with the definitions the bag was recorded with: `typestore.bag_typestore`)."""
    reader = open_reader(path)
    try:
        store = bag_typestore(reader.connections)
    finally:
        reader.close()
    for topic, msg_type, timestamp, raw in iter_raw(path, topics):
        yield topic, timestamp, store.deserialize_cdr(raw, msg_type)
