# Parameter overrides of the `field_evidence_pilot` experiment (config/experiments/field_evidence_pilot.yaml):
# the perception profile (perception_params.yaml) with the global map's field-evidence floor on
# (planning/global_costmap.py, step 6): a 7 m window whose observed cells are 10 % or more
# stereo lethal marks costs at least 6 everywhere in it. Set once before the pilot from the
# lethal-rule bench's mark counts (about 2 false marks per open-ground frame, 6 per small-rock
# field-edge frame), not tuned.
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
    # ... but their density prices the field around them: half-width 3 m (a 7 m window)
    field_evidence_radius_m: 3.0
    # the floor at full share [cost units]
    field_evidence_cost: 6.0
    # full floor at 10 % lethal marks among the window's observed cells
    field_evidence_share: 0.1
