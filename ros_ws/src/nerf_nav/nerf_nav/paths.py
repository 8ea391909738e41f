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


def recorded_scenario(recorded: str | Path | None, name: str = "") -> Path:
    """The scenario YAML a run recorded: that file where it exists here (an absolute path, or
    one relative to the repository or to the working directory), else the shipped scenario
    (config/scenarios/) of `name` or of the recorded file's name. The result may not exist
    (a generated site whose YAML is gone): the caller says so."""
    if recorded:
        p = Path(recorded)
        for candidate in ((p,) if p.is_absolute() else (REPO_ROOT / p, p)):
            if candidate.is_file():
                return candidate.resolve()
    shipped = Path(name or Path(recorded or "").name)
    return config_dir() / "scenarios" / (shipped.name if shipped.suffix else f"{shipped.name}.yaml")


def node_params(node_name: str) -> Path:
    """config/<node_name>.yaml."""
    return config_dir() / f"{node_name}.yaml"
