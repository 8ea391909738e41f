#!/usr/bin/env python3
"""Rewrite the generated result sections of README.md and docs/*.md from the committed result files.

    scripts/write_results.py [--check]

Sections are marked `<!-- generated:NAME -->` ... `<!-- /generated:NAME -->`
(nerf_nav.eval.report lists them and the file each one reads). --check writes
nothing and exits 1 when a file differs from what would be written.
"""
from __future__ import annotations

import argparse
import sys

from nerf_nav.eval.report import targets, update_text
from nerf_nav.paths import REPO_ROOT


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--check", action="store_true", help="only report files whose generated sections are stale")
    args = ap.parse_args(argv)
    stale = []
    for path in targets(REPO_ROOT):
        old = path.read_text()
        new = update_text(old, REPO_ROOT)
        if new != old:
            stale.append(path)
            if not args.check:
                path.write_text(new)
    for p in stale:
        print(f"{'stale' if args.check else 'rewrote'}: {p.relative_to(REPO_ROOT)}")
    return 1 if (args.check and stale) else 0


if __name__ == "__main__":
    sys.exit(main())
