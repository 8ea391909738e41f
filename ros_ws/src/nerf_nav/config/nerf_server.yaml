# nerf_server: serves /nerf/get_features and /nerf/render_top_down from a NeRF map
# (docs/nerf.md). Same fields and defaults as nerf_nav.nerf.map.NerfServerConfig.
# Feature layout (n_rays, patch_size_m, camera_z_m) is stored in the map file.
nerf_server:
  ros__parameters:
    map_path: ""             # NeRF map (scripts/build_map.py), relative to the cwd; the launcher gives it
    max_points: 65536        # largest GetTerrainFeatures request [points]
    max_pixels: 4000000      # largest RenderTopDown request [cells]
    cache_entries: 64        # feature responses kept in the LRU cache [-]
    torch_threads: 1         # torch.set_num_threads of the server [-]
