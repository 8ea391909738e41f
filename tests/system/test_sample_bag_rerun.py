"""The committed sample bag re-runs: `scripts/replay.py bags/sample --rerun` feeds every
recorded frame to fresh planning nodes on the tiny map and compares their commands with
the recorded ones. Map builds are deterministic per machine, so where this machine builds
the tiny map with the sample's hash the re-run must MATCH; where the hash differs (another
CPU), it must refuse with a message naming both hashes."""
from __future__ import annotations

import json
import subprocess
import sys

import pytest

from nerf_nav.bag.map_identity import map_identity
from support.maps import BUILD_TIMEOUT_S
from support.ros_graph import next_domain_id

pytestmark = pytest.mark.system

RERUN_TIMEOUT_S = 420  # start-up of three nodes and 32 lockstep frames on 2 shared cores


@pytest.mark.timeout(BUILD_TIMEOUT_S + RERUN_TIMEOUT_S + 60)
def test_sample_bag_reruns_to_match(repo_root, tmp_path, tiny_map):
    bag = repo_root / "bags" / "sample"
    info = json.loads((bag / "nerf_nav_run.json").read_text())
    assert "thinned_images_keep_every" not in info, "a thinned sample cannot re-run (scripts/make_sample_bag.py)"
    have = map_identity(tiny_map)["map_hash"]
    rerun = subprocess.run([sys.executable, str(repo_root / "scripts" / "replay.py"), str(bag), "--rerun",
                            "--domain-id", str(next_domain_id()), "--log-dir", str(tmp_path / "rerun")],
                           capture_output=True, text=True, timeout=RERUN_TIMEOUT_S)
    out = rerun.stdout + rerun.stderr
    if have != info["map_hash"]:
        assert rerun.returncode != 0 and info["map_hash"] in out and have in out, out[-2000:]
        return
    assert rerun.returncode == 0, out[-3000:]
    assert "MATCH" in rerun.stdout and "MISMATCH" not in rerun.stdout, out[-3000:]
