#!/usr/bin/env python3
"""Re-create the committed sample bag bags/sample/.

  scripts/make_sample_bag.py [--keep-every 1] [--out bags/sample]

Runs the tiny scenario through the whole graph (scripts/launch.py, lockstep,
krr_nerf, recorded), then copies the recording into --out. By default every
message is kept (about 9.5 MB for the tiny mission's 32 frames, with zstd-compressed
MCAP chunks: `nerf_nav.bag.compress`), so
`scripts/replay.py bags/sample --rerun` can feed every frame to fresh planning
nodes and compare their commands with the recorded ones (a thinned bag misses
frames, and the closed loop diverges from the first one missing). --keep-every N
keeps only every N-th frame's images, for a smaller bag that replays and inspects
but does not re-run. The sample lets a new user replay and inspect a run
(scripts/bag_info.py, scripts/replay.py, `ros2 bag info/play`) without the
simulator, and the replay tests read it.
"""
from __future__ import annotations

import argparse
import json
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

from nerf_nav.bag.compress import zstd_compress_mcap
from nerf_nav.bag.map_identity import map_identity
from nerf_nav.bag.reader import iter_raw, summarize
from nerf_nav.bag.writer import BagWriter
from nerf_nav.contract import TOPICS
from nerf_nav.paths import REPO_ROOT

IMAGE_TOPICS = ("/stereo/left/image_rect", "/stereo/right/image_rect")
MAX_BYTES = 10 * 1000 * 1000  # tracked files stay under 10 MB


def thin_copy(src: Path, dst: Path, keep_every: int) -> None:
    """Copy bag src to dst, keeping 1 of every keep_every image messages per image topic."""
    recorded = {t.name for t in summarize(src).topics}
    writer = BagWriter(dst, [t for t in TOPICS if t.name in recorded])
    seen = {t: 0 for t in IMAGE_TOPICS}
    try:
        for topic, _type, timestamp, raw in iter_raw(src):
            if topic in seen:
                seen[topic] += 1
                if (seen[topic] - 1) % keep_every:
                    continue
            writer.write(topic, timestamp, raw)
    finally:
        writer.close()


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--keep-every", type=int, default=1,
                    help="keep every N-th stereo frame's images (1: all, the bag re-runs)")
    ap.add_argument("--out", type=Path, default=REPO_ROOT / "bags" / "sample")
    ap.add_argument("--domain-id", type=int, default=97)
    args = ap.parse_args(argv)
    with tempfile.TemporaryDirectory() as tmp:
        full = Path(tmp) / "full"
        cmd = [sys.executable, str(REPO_ROOT / "scripts" / "launch.py"), "--scenario", "tiny.yaml",
               "--method", "krr_nerf", "--record", str(full), "--run-dir", str(Path(tmp) / "run"),
               "--domain-id", str(args.domain_id), "--quiet"]
        if subprocess.run(cmd).returncode != 0:
            print("make_sample_bag: the run failed", file=sys.stderr)
            return 1
        if args.out.exists():
            shutil.rmtree(args.out)
        thin_copy(full, args.out, args.keep_every)
        for mcap_file in sorted(args.out.glob("*.mcap")):
            zstd_compress_mcap(mcap_file)
        info = json.loads((full / "nerf_nav_run.json").read_text())
        info["scenario_file"] = "tiny.yaml"  # portable: resolved in config/scenarios
        info["map"] = "data/maps/tiny.nerfmap"
        if args.keep_every > 1:
            info["thinned_images_keep_every"] = args.keep_every
        ident = map_identity(REPO_ROOT / info["map"])
        train = (ident["build"] or {}).get("train_config", {})
        info["map_hash"] = ident["map_hash"]
        info["map_build"] = {"preset": "tiny", "train_seed": ident["train_seed"], "threads": train.get("threads")}
        (args.out / "nerf_nav_run.json").write_text(json.dumps(info, indent=1))
    size = sum(p.stat().st_size for p in args.out.iterdir())
    print(f"wrote {args.out}: {size / 1e6:.2f} MB")
    if size > MAX_BYTES:
        print(f"make_sample_bag: {size} bytes > {MAX_BYTES / 1e6:.0f} MB; raise --keep-every", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
