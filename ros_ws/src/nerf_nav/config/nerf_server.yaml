# nerf_server: serves /nerf/get_features and /nerf/render_top_down from a NeRF map
# (docs/nerf.md). Fields = nerf_nav.nerf.map.NerfServerConfig (units in the names).
nerf_server:
  ros__parameters:
    map_path: data/maps/small_rocks.nerfmap   # relative to $NERF_NAV_ROOT
    n_rays: 9              # rays per feature patch, 3 x 3 [-]
    patch_size_m: 1.0      # side of the square patch the rays cover [m]
    device: cpu            # auto | cpu | cuda
    cache_dir: data/cache/features   # feature raster cache ('' disables)
    max_points: 500000     # largest GetTerrainFeatures request [points]
    max_render_cells: 4000000  # largest RenderTopDown request [cells]
