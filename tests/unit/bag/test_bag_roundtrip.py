"""The bag core writes a rosbag2/MCAP directory that rosbags and mcap both read."""
import sys

import pytest
import yaml

from nerf_nav.bag.reader import iter_messages, iter_raw, summarize
from nerf_nav.bag.typestore import typestore
from nerf_nav.bag.writer import BagError, BagWriter
from nerf_nav.contract import TOPICS, topic


def _status(store, frames: int):
    cls = store.types["nerf_nav_msgs/msg/RoverStatus"]
    header = store.types["std_msgs/msg/Header"](
        stamp=store.types["builtin_interfaces/msg/Time"](sec=frames, nanosec=0), frame_id="map")
    pose = store.types["geometry_msgs/msg/Pose"](
        position=store.types["geometry_msgs/msg/Point"](x=1.0 * frames, y=2.0, z=0.0),
        orientation=store.types["geometry_msgs/msg/Quaternion"](x=0.0, y=0.0, z=0.0, w=1.0))
    values = dict(header=header, pose=pose, speed_m_s=3.5, yaw_rate_rad_s=0.0, distance_m=frames * 0.5,
                  true_cost=0.0, perceived_cost=0.0, collisions=0, field_collisions=0, frames=frames, commands=frames,
                  command_timeouts=0, distance_to_goal_m=10.0, stuck=False, goal_reached=False, state=1, message="ok")
    fields = cls.__dataclass_fields__  # a store of an older definition may lack some
    return cls(**{k: v for k, v in values.items() if k in fields})


def test_bag_writer_round_trip_rosbags_and_mcap(tmp_path):
    store = typestore()
    path = tmp_path / "bag"
    writer = BagWriter(path, TOPICS)
    for k in range(5):
        writer.write("/rover/status", 1_000_000_000 + k * 1000, store.serialize_cdr(_status(store, k), "nerf_nav_msgs/msg/RoverStatus"))
    writer.close()
    writer.close()  # idempotent

    meta = yaml.safe_load((path / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    assert meta["version"] == 9 and meta["storage_identifier"] == "mcap"
    qos_by_topic = {t["topic_metadata"]["name"]: t["topic_metadata"]["offered_qos_profiles"]
                    for t in meta["topics_with_message_count"]}
    assert qos_by_topic["/global_costmap"][0]["durability"] == "transient_local"
    assert qos_by_topic["/stereo/left/image_rect"][0]["reliability"] == "best_effort"

    summary = summarize(path)
    counts = {t.name: t.count for t in summary.topics}
    assert counts["/rover/status"] == 5 and summary.message_count == 5
    frames = [m.frames for _, _, m in iter_messages(path, ["/rover/status"])]
    assert frames == [0, 1, 2, 3, 4]

    from mcap.reader import make_reader

    mcap_file = next(path.glob("*.mcap"))
    with open(mcap_file, "rb") as f:
        reader = make_reader(f)
        channels = {c.topic: c for c in reader.get_summary().channels.values()}
        schemas = reader.get_summary().schemas
        assert schemas[channels["/rover/status"].schema_id].name == "nerf_nav_msgs/msg/RoverStatus"
        n = sum(1 for _ in reader.iter_messages(topics=["/rover/status"]))
    assert n == 5


def test_bag_writer_refuses_existing_path(tmp_path):
    (tmp_path / "exists").mkdir()
    with pytest.raises(BagError, match="already exists"):
        BagWriter(tmp_path / "exists", TOPICS)


def test_bag_reader_names_missing_and_truncated_files(tmp_path):
    with pytest.raises(BagError, match="does not exist"):
        summarize(tmp_path / "nope")
    store = typestore()
    path = tmp_path / "bag"
    writer = BagWriter(path, [topic("/rover/status")])
    for k in range(200):
        writer.write("/rover/status", k, store.serialize_cdr(_status(store, k), "nerf_nav_msgs/msg/RoverStatus"))
    writer.close()
    mcap_file = next(path.glob("*.mcap"))
    data = mcap_file.read_bytes()
    mcap_file.write_bytes(data[: len(data) // 2])
    with pytest.raises(BagError, match=str(path.name)):
        list(iter_raw(path))


def test_bag_info_script_prints_topics(tmp_path, capsys):
    sys.path.insert(0, str(__import__("pathlib").Path(__file__).resolve().parents[3] / "scripts"))
    import bag_info

    store = typestore()
    path = tmp_path / "bag"
    writer = BagWriter(path, [topic("/rover/status")])
    writer.write("/rover/status", 5, store.serialize_cdr(_status(store, 1), "nerf_nav_msgs/msg/RoverStatus"))
    writer.close()
    assert bag_info.main([str(path)]) == 0
    out = capsys.readouterr().out
    assert "/rover/status" in out and "Count: 1" in out and "mcap" in out
    assert bag_info.main([str(tmp_path / "missing")]) == 1


def test_a_bag_recorded_with_an_older_message_definition_still_reads(tmp_path):
    """A bag stores the definition of each type it holds: a RoverStatus recorded before a
    field was added is read with the bag's definition, not garbled or refused."""
    from rosbags.rosbag2 import StoragePlugin, Writer
    from rosbags.typesys import Stores, get_types_from_msg, get_typestore

    from nerf_nav.bag.typestore import _msg_dir

    text = (_msg_dir() / "RoverStatus.msg").read_text()
    old_text = "\n".join(line for line in text.splitlines() if not line.startswith("uint32 field_collisions"))
    assert old_text != text
    old = get_typestore(Stores.ROS2_JAZZY)
    old.register(get_types_from_msg(old_text, "nerf_nav_msgs/msg/RoverStatus"))
    path = tmp_path / "old_bag"
    writer = Writer(path, version=9, storage_plugin=StoragePlugin.MCAP)
    writer.open()
    conn = writer.add_connection("/rover/status", "nerf_nav_msgs/msg/RoverStatus", typestore=old)
    msg = _status(old, 3)
    writer.write(conn, 5, old.serialize_cdr(msg, "nerf_nav_msgs/msg/RoverStatus"))
    writer.close()
    (_, _, back), = list(iter_messages(path, ["/rover/status"]))
    assert (back.frames, back.distance_m, back.message) == (3, 1.5, "ok")
    assert not hasattr(back, "field_collisions")
    # and a bag of this checkout's definition reads with it
    new_path = tmp_path / "new_bag"
    bag = BagWriter(new_path, [topic("/rover/status")])
    store = typestore()
    bag.write("/rover/status", 5, store.serialize_cdr(_status(store, 4), "nerf_nav_msgs/msg/RoverStatus"))
    bag.close()
    (_, _, back), = list(iter_messages(new_path, ["/rover/status"]))
    assert back.frames == 4 and back.field_collisions == 0
