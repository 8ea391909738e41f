"""Fixtures of the closed-loop tests."""
from __future__ import annotations

import pytest

from support.maps import tiny_map_path


@pytest.fixture(scope="session")
def tiny_map():
    """The tiny site's NeRF map, built here if missing, before any graph starts.

    Without it the launcher builds the map inside its start-up, and a system test run on its
    own on a fresh clone (the node tests, which build it otherwise, not run first) waited out
    its start-up deadline. Each test that uses this fixture may be the one that builds the
    map: its pytest timeout includes support.maps.BUILD_TIMEOUT_S.
    """
    return tiny_map_path()
