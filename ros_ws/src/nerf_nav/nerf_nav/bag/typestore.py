"""A rosbags typestore with the Jazzy standard types and our nerf_nav_msgs.

`typestore()` holds this checkout's definitions. `bag_typestore(connections)` reads one
bag: a bag stores the definition of every type it holds (the MCAP schema), and a bag
recorded before one of our messages gained a field must be read with the definition it
was written with, as `ros2 bag` does.
"""
from __future__ import annotations

from functools import lru_cache
from pathlib import Path

from rosbags.interfaces import MessageDefinitionFormat
from rosbags.typesys import Stores, get_types_from_msg, get_typestore

_SOURCE_MSG_DIR = Path(__file__).resolve().parents[3] / "nerf_nav_msgs" / "msg"


def _msg_dir() -> Path:
    try:
        from ament_index_python.packages import get_package_share_directory

        installed = Path(get_package_share_directory("nerf_nav_msgs")) / "msg"
        if installed.is_dir():
            return installed
    except Exception:  # package index not sourced: use the source tree
        pass
    return _SOURCE_MSG_DIR


@lru_cache(maxsize=1)
def typestore():
    """Typestore of Stores.ROS2_JAZZY plus every nerf_nav_msgs/msg/*.msg."""
    store = get_typestore(Stores.ROS2_JAZZY)
    store.register(_own_types())
    return store


def _own_types() -> dict:
    types = {}
    for path in sorted(_msg_dir().glob("*.msg")):
        types.update(get_types_from_msg(path.read_text(), f"nerf_nav_msgs/msg/{path.stem}"))
    return types


def bag_typestore(connections):
    """The typestore to read a bag with: ours, except that each nerf_nav_msgs type the bag
    defines differently (its stored definition) is read with the bag's definition."""
    own = _own_types()
    recorded = {}
    for conn in connections:
        msgdef = getattr(conn, "msgdef", None)
        if (not conn.msgtype.startswith("nerf_nav_msgs/") or msgdef is None
                or msgdef.format != MessageDefinitionFormat.MSG or not msgdef.data):
            continue
        types = get_types_from_msg(msgdef.data, conn.msgtype)
        recorded.update({name: d for name, d in types.items() if name.startswith("nerf_nav_msgs/")})
    if all(own.get(name) == d for name, d in recorded.items()):
        return typestore()
    store = get_typestore(Stores.ROS2_JAZZY)
    store.register({**own, **recorded})
    return store
