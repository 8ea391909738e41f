"""A rosbags typestore with the Jazzy standard types and our nerf_nav_msgs."""
from __future__ import annotations

from functools import lru_cache
from pathlib import Path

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
    types = {}
    for path in sorted(_msg_dir().glob("*.msg")):
        types.update(get_types_from_msg(path.read_text(), f"nerf_nav_msgs/msg/{path.stem}"))
    store.register(types)
    return store
