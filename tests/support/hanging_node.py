"""A node whose middleware teardown hangs, for the shutdown watchdog's tests:
`python hanging_node.py MODE LIMIT_S` with MODE `sleep` (a hang that releases the GIL),
`hold_gil` (a C call that keeps it, like the Fast DDS deadlock in ~DataWriterImpl) or
`callback` (a callback that never ends, before the teardown) or `close_fails` (its outputs fail
to close, then the teardown hangs with the GIL released). Prints READY once spinning."""
from __future__ import annotations

import ctypes
import sys
import time


def main() -> int:
    mode, limit_s = sys.argv[1], float(sys.argv[2])
    from rclpy.node import Node

    from nerf_nav.nodes.runtime import run_node

    def hang() -> None:
        if mode == "hold_gil":
            ctypes.PyDLL(None).sleep(120)  # PyDLL keeps the GIL through the call
        else:
            time.sleep(120)

    class Hanging(Node):
        def __init__(self):
            super().__init__("hanging_node")
            self.create_timer(0.05, self.tick)

        def tick(self) -> None:
            print("READY", flush=True)
            if mode == "callback":
                hang()

        def close_outputs(self):
            if mode == "close_fails":
                raise OSError("disk full")

        def destroy_node(self):
            if mode != "callback":
                hang()
            return super().destroy_node()

    return run_node(Hanging, shutdown_limit_s=limit_s)


if __name__ == "__main__":
    sys.exit(main())
