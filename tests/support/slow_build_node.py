"""A node whose build spends seconds in Python code called back from C through ctypes, as
numba's JIT compile does through llvmlite: an exception raised there by a signal handler is
printed as "ignored" and lost. Prints BUILDING when the slow part starts and BUILT at its end.

    python slow_build_node.py BUILD_S
"""
from __future__ import annotations

import ctypes
import sys
import time

from nerf_nav.nodes.runtime import run_node

CALLBACK = ctypes.CFUNCTYPE(ctypes.c_int, ctypes.c_void_p, ctypes.c_void_p)


def make_node(build_s: float):
    from rclpy.node import Node

    node = Node("slow_build")
    print("BUILDING", flush=True)
    deadline = time.monotonic() + build_s

    def compare(_a, _b) -> int:  # busy Python inside a C callback (libc qsort calls it)
        while time.monotonic() < deadline:
            sum(range(1000))
        return 0

    libc = ctypes.CDLL(None)
    items = (ctypes.c_int * 2)(1, 2)
    libc.qsort(items, 2, ctypes.sizeof(ctypes.c_int), CALLBACK(compare))
    print("BUILT", flush=True)
    return node


if __name__ == "__main__":
    build_s = float(sys.argv[1])
    raise SystemExit(run_node(lambda: make_node(build_s)))
