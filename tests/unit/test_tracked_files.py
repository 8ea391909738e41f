"""Tracked files stay small enough for any git host (10 MB each); big outputs are regenerated."""
import shutil
import subprocess

import pytest

from nerf_nav.paths import REPO_ROOT

MAX_TRACKED_BYTES = 10 * 1000 * 1000


def test_no_tracked_file_over_10_mb():
    if shutil.which("git") is None or not (REPO_ROOT / ".git").exists():
        pytest.skip("not a git checkout")
    names = subprocess.run(["git", "ls-files", "-z"], cwd=REPO_ROOT, capture_output=True, check=True).stdout
    paths = [REPO_ROOT / n for n in names.decode().split("\0") if n]
    assert paths, "git ls-files listed nothing"
    big = {str(p.relative_to(REPO_ROOT)): p.stat().st_size for p in paths if p.is_file()
           and p.stat().st_size > MAX_TRACKED_BYTES}
    assert not big, f"tracked files over {MAX_TRACKED_BYTES} bytes: {big}"
