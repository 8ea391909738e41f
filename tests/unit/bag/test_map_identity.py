"""A recording names its NeRF map; a re-run checks the hash and knows how to rebuild it."""
from __future__ import annotations

from pathlib import Path

import pytest

from nerf_nav.bag.map_identity import MapMismatchError, build_command, check


def test_check_refuses_another_map_with_a_clear_message():
    check("abc", "abc", Path("m.nerfmap"))
    check(None, "whatever", Path("m.nerfmap"))  # an old recording names no map: nothing to check
    with pytest.raises(MapMismatchError, match="needs NeRF map abc, but m.nerfmap is def"):
        check("abc", "def", Path("m.nerfmap"))
    with pytest.raises(MapMismatchError, match="is missing"):
        check("abc", None, Path("m.nerfmap"))


def test_build_command_carries_the_recipe():
    cmd = build_command({"preset": "tiny", "train_seed": 3, "threads": 2}, Path("s.yaml"), Path("/d/m.nerfmap"),
                        "py", Path("build_map.py"))
    assert cmd[:2] == ["py", "build_map.py"]
    assert cmd[cmd.index("--seed") + 1] == "3" and cmd[cmd.index("--threads") + 1] == "2"
    assert cmd[cmd.index("--preset") + 1] == "tiny" and "--no-resume" in cmd
