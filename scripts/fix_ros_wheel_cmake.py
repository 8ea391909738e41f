#!/usr/bin/env python3
"""Rewrite the manylinux build paths in the ROS 2 wheels' CMake exports.

The ros-jazzy-* wheels were built in a manylinux image whose Python lived in
/opt/python/cp311-cp311. Their `*Export.cmake` files list include directories
there (the Python headers and numpy's headers); CMake fails on an imported target
whose include directory does not exist. We replace those paths with this
interpreter's. Idempotent: a fixed file no longer contains the old prefix.

Usage: fix_ros_wheel_cmake.py VENV_PREFIX
"""
import sys
import sysconfig
from pathlib import Path

OLD_PREFIX = "/opt/python/cp311-cp311"


def replacements() -> list[tuple[str, str]]:
    import numpy

    version = f"python{sys.version_info.major}.{sys.version_info.minor}"
    return [
        (f"{OLD_PREFIX}/lib/{version}/site-packages/numpy/_core/include", numpy.get_include()),
        (f"{OLD_PREFIX}/include/{version}", sysconfig.get_paths()["include"]),
    ]


def main(argv: list[str]) -> int:
    if len(argv) != 2:
        print(__doc__, file=sys.stderr)
        return 2
    prefix = Path(argv[1]) / "share"
    if not prefix.is_dir():
        print(f"fix_ros_wheel_cmake: {prefix} is not a directory", file=sys.stderr)
        return 1
    subs = replacements()
    fixed = 0
    for path in prefix.rglob("*.cmake"):
        text = path.read_text(errors="replace")
        if OLD_PREFIX not in text:
            continue
        for old, new in subs:
            text = text.replace(old, new)
        if OLD_PREFIX in text:
            print(f"fix_ros_wheel_cmake: unknown {OLD_PREFIX} path left in {path}", file=sys.stderr)
            return 1
        path.write_text(text)
        fixed += 1
    print(f"[setup] CMake exports fixed: {fixed} file(s)")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
