"""Replay planning (no rclpy): timing of a recorded stream and lockstep sensor frames.

`schedule` turns recorded receive times into wall-clock offsets at a rate;
`sensor_frames` groups the sensor topics of a lockstep recording by their header
stamp, in the order the simulator published them, so a re-run can feed one frame
at a time into fresh planning nodes and wait for the answer to each.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

from nerf_nav.bag.reader import iter_raw, open_reader
from nerf_nav.bag.typestore import bag_typestore
from nerf_nav.contract import SENSOR_TOPICS

#: sensor topics with a header whose stamp identifies the frame
_FRAME_TOPICS = ("/odom", "/stereo/left/image_rect", "/stereo/right/image_rect",
                 "/stereo/left/camera_info", "/stereo/right/camera_info")


def schedule(timestamps_ns: list[int], rate: float | None) -> list[float]:
    """Wall-clock offsets [s] at which to publish each message (rate None: all at 0)."""
    if not timestamps_ns:
        return []
    if rate is None:
        return [0.0] * len(timestamps_ns)
    if not rate > 0:
        raise ValueError(f"rate={rate}: must be > 0")
    t0 = timestamps_ns[0]
    return [(t - t0) / 1e9 / rate for t in timestamps_ns]


@dataclass
class SensorFrame:
    """Everything the simulator published for one sensor frame (raw CDR by topic)."""

    stamp: tuple[int, int]
    raw: dict[str, bytes] = field(default_factory=dict)
    clock: bytes | None = None  #: the /clock message that preceded the frame


@dataclass
class RecordedRun:
    """A lockstep recording split for a re-run."""

    goal: bytes | None
    frames: list[SensorFrame]
    commands: dict[tuple[int, int], tuple[float, float]]  #: stamp -> (v, omega) of /cmd_vel_stamped
    true_costmap: bytes | None = None  #: the simulator's latched ground truth (the oracle method's input)
    frames_published: int = 0  #: sensor frames the simulator sent (the last /rover/status.frames)

    def lost_frames(self) -> int:
        """Frames the simulator published that the bag does not hold complete (0: complete)."""
        return max(0, self.frames_published - len(self.frames))


def load_recorded_run(path: Path | str) -> RecordedRun:
    """Group the bag's sensor topics into frames by header stamp; collect the recorded commands."""
    reader = open_reader(path)
    try:
        store = bag_typestore(reader.connections)  # the bag's own definitions of our messages
    finally:
        reader.close()
    frames: dict[tuple[int, int], SensorFrame] = {}
    order: list[tuple[int, int]] = []
    goal = None
    last_clock = None
    commands = {}
    true_costmap = None
    published = 0
    for topic, msg_type, _t, raw in iter_raw(path, [*SENSOR_TOPICS, "/cmd_vel_stamped"]):
        if topic == "/goal_pose":
            goal = goal or raw
            continue
        if topic == "/sim/true_costmap":
            true_costmap = true_costmap or raw
            continue
        if topic == "/clock":
            last_clock = raw
            continue
        msg = store.deserialize_cdr(raw, msg_type)
        stamp = (int(msg.header.stamp.sec), int(msg.header.stamp.nanosec))
        if topic == "/rover/status":
            published = max(published, int(msg.frames))
            continue
        if topic == "/cmd_vel_stamped":
            commands[stamp] = (float(msg.twist.linear.x), float(msg.twist.angular.z))
            continue
        if topic not in _FRAME_TOPICS:
            continue
        if stamp not in frames:
            frames[stamp] = SensorFrame(stamp, clock=last_clock)
            order.append(stamp)
        frames[stamp].raw[topic] = raw
    complete = [frames[s] for s in order if all(t in frames[s].raw for t in _FRAME_TOPICS)]
    return RecordedRun(goal, complete, commands, true_costmap, published)
