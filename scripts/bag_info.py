#!/usr/bin/env python3
"""Print what `ros2 bag info BAG` prints: files, size, storage, duration, topics.

  scripts/bag_info.py bags/sample
"""
from __future__ import annotations

import argparse
import sys
from datetime import datetime, timezone

from nerf_nav.bag.reader import summarize
from nerf_nav.bag.writer import BagError


def _stamp(ns: int) -> str:
    dt = datetime.fromtimestamp(ns / 1e9, tz=timezone.utc)
    return f"{dt:%b %d %Y %H:%M:%S}.{ns % 1_000_000_000:09d} ({ns / 1e9:.9f})"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("bag", help="rosbag2 directory")
    args = ap.parse_args(argv)
    try:
        s = summarize(args.bag)
    except BagError as exc:
        print(f"bag_info: {exc}", file=sys.stderr)
        return 1
    files = sorted(p.name for p in s.path.iterdir() if p.suffix in (".mcap", ".db3"))
    print(f"Files:             {', '.join(files)}")
    print(f"Bag size:          {s.size_bytes / 1024 / 1024:.1f} MiB")
    print(f"Storage id:        {s.storage}")
    print(f"Duration:          {s.duration_s:.9f}s")
    print(f"Start:             {_stamp(s.start_ns)}")
    print(f"End:               {_stamp(s.end_ns)}")
    print(f"Messages:          {s.message_count}")
    width = max((len(t.name) for t in s.topics), default=0)
    for k, t in enumerate(sorted(s.topics, key=lambda t: t.name)):
        head = "Topic information: " if k == 0 else " " * 19
        print(f"{head}Topic: {t.name:<{width}} | Type: {t.msg_type} | Count: {t.count} | "
              f"Serialization Format: {t.serialization_format}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
