"""The machine results were measured on, for their provenance (no torch, no rclpy)."""
from __future__ import annotations

import os
import platform
from pathlib import Path


def cpu_model() -> str:
    """CPU model string from /proc/cpuinfo when present, else what `platform` knows."""
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.lower().startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or platform.machine()


def machine_description() -> str:
    """CPU model and core count, e.g. 'AMD EPYC, 2 cores'."""
    return f"{cpu_model()}, {os.cpu_count()} cores"
