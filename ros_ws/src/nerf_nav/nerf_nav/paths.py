"""Where nerf-nav's files live: config (installed share dir or source tree), repo."""
from __future__ import annotations

from pathlib import Path

_PACKAGE_SRC = Path(__file__).resolve().parents[1]  # ros_ws/src/nerf_nav
REPO_ROOT = _PACKAGE_SRC.parents[2]


def config_dir() -> Path:
    """ros_ws/src/nerf_nav/config (the source tree; the installed share dir if not there)."""
    if (_PACKAGE_SRC / "config").is_dir():
        return _PACKAGE_SRC / "config"
    from ament_index_python.packages import get_package_share_directory

    return Path(get_package_share_directory("nerf_nav")) / "config"


def scenario_path(name_or_path: str | Path) -> Path:
    """A scenario file: an existing path, or a name/file in config/scenarios/."""
    p = Path(name_or_path)
    if p.exists():
        return p.resolve()
    name = p.name if p.suffix else f"{p.name}.yaml"
    return config_dir() / "scenarios" / name


def node_params(node_name: str) -> Path:
    """config/<node_name>.yaml."""
    return config_dir() / f"{node_name}.yaml"
