"""The jazzy-shaped `main()` shared by every node, and per-process thread caps.

Seven node processes share two cores: each caps torch/BLAS threads (1 by default,
NERF_NAV_THREADS to change) before any heavy import, and spins an executor that
sleeps when idle (no busy polling).
"""
from __future__ import annotations

import logging
import os
import sys
from typing import Callable

from nerf_nav.errors import NerfNavError


def cap_threads(n_threads: int | None = None) -> int:
    """Limit BLAS/OpenMP/torch threads of this process; returns the cap."""
    n = int(n_threads or os.environ.get("NERF_NAV_THREADS", "1"))
    for var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
        os.environ.setdefault(var, str(n))
    if "torch" in sys.modules:
        import torch

        torch.set_num_threads(n)
    try:
        import cv2

        cv2.setNumThreads(n)
    except ImportError:
        pass
    return n


def wall_timer(node, period_s: float, callback):
    """A timer on the steady clock: it fires even while sim time (/clock) stands still,
    e.g. before the run starts or while the simulator waits in lockstep."""
    from rclpy.clock import Clock, ClockType

    return node.create_timer(period_s, callback, clock=Clock(clock_type=ClockType.STEADY_TIME))


def run_node(make_node: Callable[[], object], args: list[str] | None = None, multithreaded: bool = False) -> int:
    """Init rclpy, build the node, spin until shutdown; always clean up.

    A NerfNavError while building the node (bad config, missing map) is a clear
    one-line error and exit status 1, not a traceback wall or a crash loop.
    """
    import rclpy
    from rclpy.executors import ExternalShutdownException, MultiThreadedExecutor, SingleThreadedExecutor

    cap_threads()
    # Cores log with the logging module (style.md point 11): show INFO and up.
    logging.basicConfig(level=logging.INFO, format="[%(levelname)s] [%(name)s]: %(message)s")
    rclpy.init(args=args)
    node = None
    status = 0
    try:
        node = make_node()
        executor = MultiThreadedExecutor(num_threads=2) if multithreaded else SingleThreadedExecutor()
        executor.add_node(node)
        executor.spin()
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    except NerfNavError as exc:
        name = getattr(node, "get_name", lambda: "node")() if node is not None else "node"
        print(f"[{name}] fatal: {exc}", file=sys.stderr, flush=True)
        status = 1
    finally:
        if node is not None:
            node.destroy_node()
        rclpy.try_shutdown()
    return status
