# Global costmap updater (nerf_nav.planning.global_costmap.GlobalCostmapConfig; clusters.* = nerf_nav.planning.clusters.ClusterConfig); defaults mirror the dataclasses.
costmap_updater:
  ros__parameters:
    # 'krr_nerf' (the paper: per-cluster KRR on NeRF rays), 'krr_nerf_hazard' (shared regression on NeRF hazard features), 'krr_nerf_position' (per-cluster KRR on NeRF rays and the cell position), 'none' (baseline), 'naive', 'krr_position', 'oracle'
    method: krr_nerf
    # ridge penalty of the per-cluster linear KRR [cost^2 per feature^2] (authors: 1)
    lambda_: 1.0
    # fit an unregularised bias per cluster (False = sklearn KernelRidge) [-]
    fit_intercept: true
    # prediction vs prior in a touched cluster: 'replace' (authors) or 'max'
    merge_policy: replace
    # bound of each cluster's sample history, newest cells kept [count]
    max_samples_per_cluster: 20000
    # a cluster with fewer history cells gets no prediction, only observed cells [count]
    min_samples_to_fit: 5
    # cost of a lethal cell [cost units]
    lethal_cost: 10.0
    # KRR predictions are clipped to [0, this] (<= lethal_cost) [cost units]
    max_predicted_cost: 9.9
    # observed cells enter the global map clipped to this (<= lethal_cost): below it, stereo's lethal cells are
    # very costly there, not walls (the arcs still see them lethal); docs/planning.md [cost units]
    max_observed_cost: 10.0
    # cells with this cluster label never receive predictions [-]
    ignore_label: -1
    # 'krr_nerf' regressors: 'relative' (each ray's depth minus its patch mean, i.e. local shape) or 'absolute' (the paper's raw depth; see module docstring)
    depth_features: relative
    # 'offset': cells not yet observed or predicted take prior + quantile(observed) - median(prior there), 'none': the raw prior (the paper; see module docstring)
    prior_calibration: offset
    # 'krr_nerf_hazard': window of the NeRF hazard features [m]
    hazard_window_m: 5.0
    # 'krr_nerf_hazard': ridge penalty of the shared weights per observed cell (mean-squared-error scale) [cost^2 per std^2]
    shared_lambda: 0.01
    # 'krr_nerf_hazard': ridge penalty of each cluster's offset, in observed cells: a cluster seen in n cells keeps n / (n + this) of its mean residual [cells]
    offset_lambda: 20.0
    # 'krr_nerf_hazard': observed cells before the shared model predicts [count]
    min_samples_shared: 50
    # 'krr_nerf_hazard': at most this many observed cells in a fit (evenly strided, deterministic) [count]
    max_samples_shared: 40000
    # 'krr_nerf_hazard' model: 'linear' (b + w . h + cluster offsets) or 'isotonic' (cost a non-decreasing function of the NeRF's 5 m roughness alone, no clusters; module docstring) [-]
    shared_model: linear
    # 'isotonic': a cell is predicted only where at least this many observed cells are as rough or rougher; rougher ground keeps the calibrated prior [count]
    isotonic_min_support: 20
    # 'isotonic': ground rougher than the support keeps the calibrated 'prior', or costs f's top, what the roughest seen ground cost ('extend': isotonic_min_support then does not apply) [-]
    isotonic_beyond_support: prior
    # 'offset' lifts the prior to this quantile of the observed non-lethal costs [fraction] (higher = warier of unseen terrain)
    prior_calibration_quantile: 0.95
    # repeated views of a cell: 'newest' wins, or 'mean' of its non-lethal views (a newest lethal view stays lethal)
    observation_fusion: newest
    observation_fusion_max_count: 4
    # field-evidence floor: every cell of a (2r + 1) m square window whose observed cells are this share lethal
    # or more costs at least field_evidence_cost (proportionally less below it); 0 = off [m]
    field_evidence_radius_m: 0.0
    # the floor at full share, below lethal: it prices a field's cheap gaps, it never makes a wall [cost units]
    field_evidence_cost: 6.0
    # share of lethal marks among a window's observed cells that gives the full floor [fraction]
    field_evidence_share: 0.1
    # a window with fewer observed cells gives no floor [count]
    field_evidence_min_observed: 10
    # where the floor's lethal share comes from: 'window' (each window's observed cells) or 'nerf_roughness'
    # (an isotonic function of the NeRF's 5 m roughness fitted on the windows with evidence, read for every
    # cell, seen or not: the marks at a field's edge price the rest of the field; needs krr_nerf or krr_nerf_hazard) [-]
    field_evidence_model: window
    # 'nerf_roughness': quantile bins of the map's NeRF roughness [count]
    field_evidence_bins: 64
    # 'nerf_roughness': a bin enters the fit once this many of its cells have window evidence [count]
    field_evidence_min_support: 50
    clusters:
      # 'kmeans' (features + k-means + connected components) or 'felzenszwalb'
      method: kmeans
      # k-means classes [count]
      n_clusters: 4
      # Gaussian std of the local feature window [m]
      feature_sigma_m: 3.0
      # weight of the standardised albedo feature [-]
      w_albedo: 0.1
      # weight of the standardised texture (local grey std) feature [-]
      w_texture: 0.3
      # weight of the standardised slope feature [-]
      w_slope: 0.3
      # weight of the standardised height roughness feature [-]
      w_rough: 1.0
      # split every class into 8-connected components (spatial clusters) [-]
      split_connected: true
      # components smaller than this are merged into the nearest larger one [m^2]
      min_cluster_area_m2: 200.0
      # k-means Lloyd iterations [count]
      kmeans_iters: 30
      # k-means is fitted on at most this many random cells, then all are assigned [count]
      kmeans_max_samples: 20000
      # felzenszwalb scale (larger = bigger segments) [-]
      felzenszwalb_scale: 1000.0
      # seed of the k-means RNG [-]
      seed: 0
