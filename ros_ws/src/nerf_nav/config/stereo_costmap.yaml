# Stereo local costmap (nerf_nav.planning.stereo_costmap.StereoCostmapConfig); defaults mirror the dataclass.
stereo_costmap:
  ros__parameters:
    # edge of one local costmap cell [m]
    cell_size_m: 1.0
    # grid extent ahead of the rover; the grid is d_thresh ahead x 2*d_thresh across [m]
    d_thresh_m: 20.0
    # points with depth (optical z) beyond this are dropped [m]
    max_depth_m: 10.0
    # cells with fewer 3-D points are unknown (NaN) [count]
    min_points: 10
    # weight of the plane-fit slope (rise over run) [cost units per m/m]
    w_slope: 1.0
    # weight of the roughness (residual RMS about the plane) [cost units per m]
    w_rough: 20.0
    # weight of the step height (robust peak-to-peak residual) [cost units per m]
    w_step: 10.0
    # image-contrast layer (grey std/mean of each cell's pixels; docs/planning.md "Sensor model")
    # cost added at full image contrast (0: geometric cost only; the layer is still computed) [cost units]
    # off by default: its closed-loop effect is not shown yet (docs/planning.md); 6.0 is the measured setting
    w_contrast: 0.0
    # grey-level std/mean at or below which the contrast term is 0 [-]
    contrast_floor: 0.06
    # grey-level std/mean at or above which the contrast term is w_contrast [-]
    contrast_full: 0.2
    # a cell with contrast >= this and a step >= fused_step_ratio x the lethal step is lethal (0: off) [-]
    contrast_lethal: 0.0
    # the step, as a fraction of the lethal step at the cell's range, that strong contrast makes lethal [-]
    fused_step_ratio: 0.3
    # the contrast layer also uses pixels up to this depth (0: max_depth_m); beyond max_depth_m a cell has no plane fit [m]
    contrast_max_depth_m: 16.0
    # the contrast cost term uses the mean contrast of the known cells in this k x k window, odd (1: the cell alone); the lethal rule and last_contrast keep each cell's own contrast [cells]
    contrast_window_cells: 1
    # cost of a cell seen only by the contrast layer, before its contrast term (typical benign ground) [cost units]
    far_ground_cost: 1.0
    # range-dependent stereo noise removed from each term (0 = raw terms; measured medians in docs/planning.md)
    # stereo slope noise per metre of range, removed in quadrature [m/m per m]
    noise_slope_per_m: 0.0
    # stereo roughness noise at zero range, subtracted [m]
    noise_rough_m: 0.0
    # stereo roughness noise growth per metre of range, subtracted [m/m]
    noise_rough_per_m: 0.0
    # stereo step noise at zero range, subtracted [m]
    noise_step_m: 0.0
    # stereo step noise growth per metre of range, subtracted [m/m]
    noise_step_per_m: 0.0
    # step height at or above which a cell is lethal, at zero range [m] (sim clearance)
    lethal_step_height_m: 0.12
    # the lethal step threshold grows by this per metre of cell range (stereo noise) [m/m]
    lethal_step_per_m: 0.01
    # drop pixels whose flat-ground disparity exceeds the SGBM search range [-]
    drop_beyond_disparity_range: true
    # plane slope at or above which a cell is lethal [m/m] (1.0 = 45 deg)
    max_slope: 1.0
    # cost of a lethal cell; also the clip limit of every cost [cost units]
    lethal_cost: 10.0
    # quantile of the height above (and 1-q below) the local ground plane for the step [fraction]
    step_quantile: 0.95
    # the local ground plane for the step is fitted on this k x k window of cells, odd [cells]
    ground_window_cells: 5
    # StereoSGBM minDisparity [px]
    sgbm_min_disparity: 0
    # StereoSGBM numDisparities, multiple of 16 [px]; min depth = fx*B/num
    sgbm_num_disparities: 96
    # StereoSGBM blockSize, odd [px]
    sgbm_block_size: 5
    # StereoSGBM P1 per channel per block pixel: P1 = sgbm_p1 * cn * block^2 [-]
    sgbm_p1: 8
    # StereoSGBM P2 per channel per block pixel: P2 = sgbm_p2 * cn * block^2 [-]
    sgbm_p2: 32
    # StereoSGBM uniquenessRatio [percent]
    sgbm_uniqueness_ratio: 10
    # StereoSGBM speckleWindowSize, 0 disables speckle filtering [px]
    sgbm_speckle_window_size: 100
    # StereoSGBM speckleRange (x16 internally) [px]
    sgbm_speckle_range: 2
    # StereoSGBM disp12MaxDiff, left-right check, <0 disables [px]
    sgbm_disp12_max_diff: 1
    # StereoSGBM preFilterCap [intensity]
    sgbm_pre_filter_cap: 31
    # StereoSGBM mode: 'hh' (full 8-path, most accurate here), 'sgbm' (5 paths), '3way', 'hh4'
    sgbm_mode: hh
    # rock classifier (docs/planning.md "The rock classifier"): off by default; the weights are the fit of
    # scripts/bench_rock_model.py (docs/results/rock_model.json)
    # lethal where the rock score >= 0, instead of the step and fused rules, on cells with a plane fit and a contrast; a slope >= max_slope stays lethal [-]
    rock_model: false
    # rock score at zero step ratio and contrast [-]
    rock_bias: -1.32227
    # rock score per unit of step ratio (step / lethal step at the range) [-]
    rock_w_step_ratio: -0.00735266
    # rock score per unit of the cell's own grey-level std/mean [-]
    rock_w_contrast: 8.36219
    # rock score per unit of the mean contrast of the cell's rock_window_cells window [-]
    rock_w_contrast_pooled: 6.11169
    # window of the pooled contrast of the rock score, odd [cells]
    rock_window_cells: 3
    # rock score per unit of the sun's shadow length per metre of height, 1 / tan(sun_elevation_deg) (a lower sun casts longer shadows) [-]
    rock_w_sun_shadow: -0.155599
    # the sun's elevation above the horizon during the mission, from the ephemeris (the launcher gives the scenario's); 0: not known [deg]
    sun_elevation_deg: 0.0
