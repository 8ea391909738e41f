"""Procedural lunar terrain (no rclpy): the names of its focused modules in one place.

  * ``heightfield``: ``HeightGrid``, fractal relief (``spectral_noise``), the coarse and
    fine grids of a scenario (``build_grids``, ``TerrainLayersConfig``);
  * ``craters``: ``Craters``, ``sample_craters``, ``crater_profile``, ``add_craters``;
  * ``rocks``: ``RockSet``, field outlines (``points_in_polygon``, ``in_rock_field``),
    ``sample_rocks`` (``RockShapeConfig``);
  * ``rock_index``: ``RockIndex`` (``RockIndexConfig``), height and contact look-ups;
  * ``sun_horizon``: ``sun_horizon_grid``, the relief's cast shadows.
``from nerf_nav.sim.terrain import ...`` keeps working for all of them.
"""
from __future__ import annotations

from nerf_nav.sim.craters import Craters, add_craters, crater_profile, sample_craters
from nerf_nav.sim.heightfield import (DETAIL_CUTOFF_M, TAPER_M, HeightGrid, TerrainLayersConfig, _spectral_noise,
                                      build_grids, spectral_noise)
from nerf_nav.sim.rock_index import RockIndex, RockIndexConfig
from nerf_nav.sim.rocks import RockSet, RockShapeConfig, _sample_rocks_in, in_rock_field, points_in_polygon, sample_rocks
from nerf_nav.sim.sun_horizon import sun_horizon_grid

__all__ = ["DETAIL_CUTOFF_M", "TAPER_M", "Craters", "HeightGrid", "RockIndex", "RockIndexConfig", "RockSet",
           "RockShapeConfig", "TerrainLayersConfig", "_sample_rocks_in", "_spectral_noise", "add_craters",
           "build_grids", "crater_profile", "in_rock_field", "points_in_polygon", "sample_craters", "sample_rocks",
           "spectral_noise", "sun_horizon_grid"]
