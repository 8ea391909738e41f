"""Load a CLI under scripts/ as a module, to test its functions without a subprocess."""
from __future__ import annotations

import importlib.util
from pathlib import Path
from types import ModuleType

from nerf_nav.paths import REPO_ROOT


def load_script(file_name: str, module_name: str | None = None) -> ModuleType:
    """scripts/<file_name> executed as module `module_name` (default: the file's stem; give another
    where the stem shadows a package, e.g. launch.py and ROS's `launch`)."""
    path = REPO_ROOT / "scripts" / file_name
    spec = importlib.util.spec_from_file_location(module_name or Path(file_name).stem, path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module
