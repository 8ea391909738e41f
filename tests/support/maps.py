"""The tiny NeRF map the node tests serve (built once, ~1 min, if missing)."""
from __future__ import annotations

import subprocess
import sys

from nerf_nav.paths import REPO_ROOT, scenario_path

TINY_MAP = REPO_ROOT / "data" / "maps" / "tiny.nerfmap"
#: wall-clock limit of building it [s] (measured: about a minute on 2 cores); a test that may
#: build it carries a pytest timeout of at least this plus its own waits
BUILD_TIMEOUT_S = 420


def tiny_map_path():
    if not TINY_MAP.exists():
        cmd = [sys.executable, str(REPO_ROOT / "scripts" / "build_map.py"), "--scenario",
               str(scenario_path("tiny.yaml")), "--preset", "tiny", "--out", str(TINY_MAP), "--quiet"]
        assert subprocess.run(cmd, timeout=BUILD_TIMEOUT_S).returncode == 0, "building the tiny map failed"
    return TINY_MAP
