# Parameter overrides of the `nerf_risk_pilot` experiment (config/experiments/nerf_risk_pilot.yaml):
# the field-evidence profile (perception_field_evidence_params.yaml: the perception profile with
# the global map's field-evidence floor, a 7 m window whose observed cells are 10 % or more stereo
# lethal marks costs at least 6) with the floor's share predicted from the NeRF's 5 m roughness
# for every cell (field_evidence_model nerf_roughness, planning/global_costmap.py): the marks seen
# at a field's edge price the part of the field not yet seen. Bins and support are the dataclass
# defaults, set once before the pilot, not tuned.
stereo_costmap:
  ros__parameters:
    # image-contrast cost term: up to 6 cost units at full grey-level contrast
    w_contrast: 6.0
    # contrast >= 0.15 together with a step >= 0.3 x the lethal step makes a cell lethal
    contrast_lethal: 0.15
arc_selector:
  ros__parameters:
    # one command holds for one 2 s sensor period: cap the speed by the seen-clear distance
    sensor_period_s: 2.0
costmap_updater:
  ros__parameters:
    # stereo's lethal cells are costly, not walls, in the global map
    max_observed_cost: 9.9
    # the field-evidence floor: half-width 3 m (a 7 m window)
    field_evidence_radius_m: 3.0
    # the floor at full share [cost units]
    field_evidence_cost: 6.0
    # full floor at 10 % lethal marks
    field_evidence_share: 0.1
    # the share as a non-decreasing function of the NeRF's 5 m roughness, for every cell
    field_evidence_model: nerf_roughness
